"""One depth image of the hand camera, back-projected through the camera the robot believes.

The hand camera is the ZED2, a stereo camera: it gives depth as well as colour. The robot turns
every pixel of a depth image into a point through the intrinsics and the camera pose it
*believes* (the same hand-eye calibration and arm error as its localization: no truth), so a
look at a piece (:mod:`twin.closedloop.recentre`) and the check of its calibration on its own
gripper (:mod:`twin.closedloop.finger_check`) see the world as the robot's belief places it. The
depth carries relative Gaussian noise (:data:`twin.config.DEPTH_NOISE_RELATIVE`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from twin import config
from twin.closedloop.error_model import ErrorDraw
from twin.perception.projection import camera_to_world
from twin.scenes.builder import TwinScene
from twin.scenes.render import SceneRenderer, extrinsics, intrinsics

#: The hand camera's view name and the depth image size (px).
VIEW = "hand"
SIZE = (640, 360)


@dataclass(frozen=True)
class DepthView:
    """A depth image as the robot sees it.

    Attributes:
        camera_points: (H, W, 3) each pixel's point in the believed camera's optical frame (m).
        T_world_camera: The believed camera pose (4 x 4, optical frame).
    """

    camera_points: np.ndarray
    T_world_camera: np.ndarray

    def world_points(self, stride: int = 1) -> np.ndarray:
        """(N, 3) the points (every ``stride``-th pixel per axis) in the believed world."""
        points = self.camera_points[::stride, ::stride].reshape(-1, 3)
        return camera_to_world(points, self.T_world_camera)


def take_depth_view(scene: TwinScene, renderer: SceneRenderer, draw: ErrorDraw,
                    rng: np.random.Generator, size: tuple[int, int] = SIZE) -> DepthView:
    """Render the hand camera's depth where the arm stands; back-project it (see the module).

    Args:
        scene: The scene, its arm where the image is taken.
        renderer: The scene's renderer.
        draw: The robot's errors (its believed camera pose and intrinsics).
        rng: Generator of the depth noise.
        size: (width, height) of the image.
    """
    width, height = size
    depth = renderer.render(VIEW, width, height, depth=True).astype(float)
    depth = depth * (1.0 + config.DEPTH_NOISE_RELATIVE * rng.standard_normal(depth.shape))
    K = intrinsics(scene, VIEW, width, height).matrix()
    scale = width / config.CAMERA_WIDTH  # the principal-point error is given at HD1080
    Kb = draw.believed_intrinsics(K)
    Kb[:2, 2] = K[:2, 2] + (Kb[:2, 2] - K[:2, 2]) * scale
    T = draw.believed_camera(extrinsics(scene, VIEW), draw.arm_board)
    v, u = np.mgrid[0:height, 0:width]
    x = (u - Kb[0, 2]) / Kb[0, 0] * depth
    y = (v - Kb[1, 2]) / Kb[1, 1] * depth
    return DepthView(np.stack([x, y, depth], axis=-1), T)
