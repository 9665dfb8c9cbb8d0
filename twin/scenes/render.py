"""Off-screen rendering of a scene's named views, and the cameras' intrinsics and extrinsics.

MuJoCo picks its GL back end from ``MUJOCO_GL``; :mod:`twin` sets it to ``egl`` when unset, so
the same code renders with Mesa's software EGL on a server and with the GPU's EGL on a GPU node.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import mujoco
import numpy as np

from twin import config
from twin.errors import OutputError, UnknownViewError
from twin.scenes import robot, views
from twin.scenes.builder import PANDA_PREFIX, TwinScene


def camera_name(scene: TwinScene, view: str) -> str:
    """Return the model's camera name for a view (the hand camera carries the Panda prefix).

    Raises:
        UnknownViewError: For a view the scene does not have.
    """
    name = PANDA_PREFIX + robot.HAND_CAMERA if view == "hand" else view
    if mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_CAMERA, name) < 0:
        raise UnknownViewError(f"unknown view {view!r}: choose one of {', '.join(views.VIEWS)}")
    return name


def intrinsics(scene: TwinScene, view: str, width: int, height: int) -> config.CameraIntrinsics:
    """Return the pinhole intrinsics of a view rendered at width x height (MuJoCo's projection)."""
    cam_id = scene.model.camera(camera_name(scene, view)).id
    return config.CameraIntrinsics(width, height, float(scene.model.cam_fovy[cam_id]))


def extrinsics(scene: TwinScene, view: str) -> np.ndarray:
    """Return the 4x4 world pose of a view's camera in OpenCV's optical frame (z forward, y down)."""
    cam = scene.data.cam(camera_name(scene, view))
    T = np.eye(4)
    T[:3, :3] = cam.xmat.reshape(3, 3) @ robot.CV_TO_MUJOCO
    T[:3, 3] = cam.xpos
    return T


class SceneRenderer:
    """Renders the views of one scene; keeps one GL context per image size.

    Args:
        scene: The scene.
    """

    def __init__(self, scene: TwinScene):
        self.scene = scene
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}

    def _renderer(self, width: int, height: int) -> mujoco.Renderer:
        key = (width, height)
        if key not in self._renderers:
            off = self.scene.model.vis.global_
            if width > off.offwidth or height > off.offheight:
                raise ValueError(
                    f"{width}x{height} exceeds the scene's off-screen buffer "
                    f"{off.offwidth}x{off.offheight}: build it with SceneConfig(offscreen=...)"
                )
            self._renderers[key] = mujoco.Renderer(self.scene.model, height, width)
        return self._renderers[key]

    def render(self, view: str, width: int, height: int, *, segmentation: bool = False,
               depth: bool = False) -> np.ndarray:
        """Render a view as an (H, W, 3) uint8 RGB image (or segmentation / depth)."""
        renderer = self._renderer(width, height)
        renderer.update_scene(self.scene.data, camera=camera_name(self.scene, view))
        if segmentation:
            renderer.enable_segmentation_rendering()
        elif depth:
            renderer.enable_depth_rendering()
        try:
            return renderer.render().copy()
        finally:
            renderer.disable_segmentation_rendering()
            renderer.disable_depth_rendering()

    def close(self) -> None:
        """Free the GL contexts."""
        for renderer in self._renderers.values():
            renderer.close()
        self._renderers.clear()

    def __enter__(self) -> "SceneRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def write_png(path: str | os.PathLike, rgb: np.ndarray) -> Path:
    """Write an RGB image as PNG, creating the parent folder.

    Raises:
        OutputError: If the file cannot be written.
    """
    out = Path(path)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        ok = cv2.imwrite(str(out), np.ascontiguousarray(rgb[..., ::-1]))
    except (OSError, cv2.error) as exc:
        raise OutputError(f"cannot write {out}: {exc}") from None
    if not ok:
        raise OutputError(f"cannot write {out} (is the folder writable and the suffix .png?)")
    return out



#: Version of the camera JSON written by :func:`camera_record` (``twin render --camera-out``).
CAMERA_FORMAT = "chess-twin-camera/1"


def camera_record(scene: TwinScene, view: str, width: int, height: int) -> dict:
    """Return a view's camera as a JSON-serialisable dict.

    Keys: ``format``, ``view``, ``width``, ``height``, ``fovy_deg``, ``K`` (3x3, OpenCV pixel
    convention: the top-left pixel's centre at (0, 0)) and ``T_world_cam`` (4x4 pose of the
    OpenCV optical frame, x right, y down, z forward, in the world frame: robot base at the
    origin, z up).
    """
    intr = intrinsics(scene, view, width, height)
    return {
        "format": CAMERA_FORMAT,
        "view": view,
        "width": width,
        "height": height,
        "fovy_deg": intr.fovy_deg,
        "K": intr.matrix().tolist(),
        "T_world_cam": extrinsics(scene, view).tolist(),
    }
