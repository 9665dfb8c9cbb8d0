"""The robot's belief from its own localization: hover captures -> markers -> board -> world model.

As ``twin localize`` does, and as the real robot does (SPEC, "Board and markers"): the arm at the
hover pose, the hand camera's captures through the capture model (auto exposure, sensor noise),
marker detection, each marker's position through the camera pose and intrinsics the robot
*believes*, the average over :data:`~twin.config.LOCALIZATION_CAPTURES` captures and the grid fit
(:func:`twin.perception.pipeline.localize_detections`). The believed camera carries one trial's
errors (:class:`~twin.closedloop.error_model.ErrorDraw`): hand-eye calibration, intrinsics, the
arm's positioning at the hover pose; the board height its own error.

:class:`HoverCapture` renders the clean hover image of a scene once (the arm briefly set to the
hover pose, then back); :func:`localize_belief` adds each capture's fresh sensor noise and
localizes. :func:`hover_hand_eye` checks the calibration on the gripper in a depth image at the
hover pose (:mod:`twin.closedloop.finger_check`), for a robot that recalibrates its belief before
it moves. A benchmark condition reuses the clean image for its trials: between them only the
piece's yaw changes, which the markers do not see. (``twin localize`` also jitters the lights
between captures; the benchmark's captures differ by their sensor noise only.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import mujoco
import numpy as np

from twin import config
from twin.closedloop.depth_view import take_depth_view
from twin.closedloop.error_model import ErrorDraw
from twin.closedloop.finger_check import GripperModel, HandEyeCheck, measure
from twin.perception import markers as _markers
from twin.perception.localization_scene import LOCALIZATION_VIEW, set_arm_pose
from twin.perception.localize import BoardFit
from twin.perception.pipeline import localize_detections
from twin.robot.world_model import WorldModel
from twin.assets.robot import TCP_SITE
from twin.scenes.builder import PANDA_PREFIX, TwinScene
from twin.scenes.lights import SceneLights
from twin.scenes.render import SceneRenderer, extrinsics, intrinsics
from twin.scenes.sensor import add_noise, auto_exposure

#: Size of the hover captures (the ZED2's HD1080, as on the robot).
CAPTURE_SIZE = (config.CAMERA_WIDTH, config.CAMERA_HEIGHT)


@dataclass(frozen=True)
class HoverCapture:
    """A clean (noise-free) hover capture and the true camera it was taken with.

    Attributes:
        image: (H, W, 3) uint8 RGB at the metered exposure, without sensor noise.
        K: True 3x3 intrinsics.
        T_world_cam: True 4x4 optical-frame pose.
        exposure: The exposure auto exposure metered.
        hand_yaw: The hand's yaw at the hover pose (its fingers' closing direction, rad).
        camera_from_tcp: World (3,) vector from the TCP to the camera at the hover pose (the
            arm's forward kinematics: the robot's model of itself).
    """

    image: np.ndarray
    K: np.ndarray
    T_world_cam: np.ndarray
    exposure: float
    hand_yaw: float = 0.0
    camera_from_tcp: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def take(cls, scene: TwinScene, renderer: SceneRenderer,
             size: tuple[int, int] = CAPTURE_SIZE) -> "HoverCapture":
        """Render the hover view of a scene as it stands, the arm set to the hover pose and back.

        The arm's joints (positions, velocities, controls) are restored afterwards.
        """
        data = scene.data
        saved = data.qpos.copy(), data.qvel.copy(), data.ctrl.copy()
        lights = SceneLights(scene)
        try:
            set_arm_pose(scene, LOCALIZATION_VIEW)
            width, height = size
            exposure = auto_exposure(renderer, LOCALIZATION_VIEW, lights)
            lights.set_exposure(exposure)
            image = renderer.render(LOCALIZATION_VIEW, width, height)
            K = intrinsics(scene, LOCALIZATION_VIEW, width, height).matrix()
            T = extrinsics(scene, LOCALIZATION_VIEW)
            tcp = data.site(PANDA_PREFIX + TCP_SITE)
            closing = tcp.xmat.reshape(3, 3)[:, 1]
            hand_yaw = math.atan2(closing[1], closing[0])
            camera_from_tcp = extrinsics(scene, "hand")[:3, 3] - tcp.xpos
        finally:
            lights.restore()
            data.qpos[:], data.qvel[:], data.ctrl[:] = saved
            mujoco.mj_forward(scene.model, data)
        return cls(image, K, T, float(exposure), hand_yaw, camera_from_tcp.copy())

    def believed_camera(self, draw: ErrorDraw) -> np.ndarray:
        """The hover camera's pose as the robot believes it (4 x 4): through the draw's
        calibration and its arm error at the hover pose."""
        return draw.believed_camera(self.T_world_cam, draw.arm_hover)


@dataclass(frozen=True)
class Localization:
    """One localization: the fit and what it was made through."""

    fit: BoardFit
    board_pose: config.BoardPose
    markers_seen: list[list[int]]


def localize_belief(capture: HoverCapture, draw: ErrorDraw, rng: np.random.Generator,
                    captures: int = config.LOCALIZATION_CAPTURES) -> Localization:
    """Localize the board from ``captures`` noisy copies of a clean capture, through the errors.

    Raises:
        twin.errors.MarkersNotFoundError, twin.errors.InconsistentMarkersError,
            twin.errors.BoardNotInViewError: When the localization fails, as ``twin localize``.
    """
    detections = [_markers.detect_markers(add_noise(capture.image, draw.image_noise, rng))
                  for _ in range(captures)]
    K = draw.believed_intrinsics(capture.K)
    T = capture.believed_camera(draw)
    h, w = capture.image.shape[:2]
    fit = localize_detections(detections, K, T, expected_pose=config.BoardPose(),
                              image_size=(w, h))
    pose = replace(fit.pose, z=fit.pose.z + draw.board_height)
    return Localization(fit, pose, [sorted(d) for d in detections])


def localized_world(
    scene: TwinScene, capture: HoverCapture, draw: ErrorDraw, rng: np.random.Generator,
    compensation: tuple[float, float] = (0.0, 0.0),
) -> tuple[WorldModel, Localization]:
    """Return the robot's world model from its localization (and the localization)."""
    loc = localize_belief(capture, draw, rng)
    return WorldModel.localized(scene, loc.board_pose, compensation), loc


def hover_hand_eye(scene: TwinScene, renderer: SceneRenderer, draw: ErrorDraw,
                   rng: np.random.Generator, gripper: GripperModel
                   ) -> tuple[HandEyeCheck, tuple[float, float, float] | None]:
    """Check the calibration on the gripper in a depth image at the hover pose.

    The arm is set to the hover pose and back, as for :meth:`HoverCapture.take`; the check and
    the error in the camera's optical frame (None if the gripper was not found) are
    :func:`twin.closedloop.finger_check.measure`'s.
    """
    data = scene.data
    saved = data.qpos.copy(), data.qvel.copy(), data.ctrl.copy()
    try:
        set_arm_pose(scene, LOCALIZATION_VIEW)
        view = take_depth_view(scene, renderer, draw, rng)
        return measure(view, data, gripper, np.asarray(draw.arm_board, dtype=float))
    finally:
        data.qpos[:], data.qvel[:], data.ctrl[:] = saved
        mujoco.mj_forward(scene.model, data)
