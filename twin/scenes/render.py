"""Off-screen rendering of a scene's named views, and the cameras' intrinsics and extrinsics.

MuJoCo picks its GL back end from ``MUJOCO_GL``; :mod:`twin` sets it to ``egl`` when unset, so
the same code renders with Mesa's software EGL on a server and with the GPU's EGL on a GPU node.

Each image leaves out what its view cannot show (:mod:`twin.scenes.culling`); the image is
the same.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import cv2
import mujoco
import numpy as np

from twin import config
from twin.assets import robot
from twin.errors import OutputError, UnknownViewError
from twin.scenes import views
from twin.scenes.builder import PANDA_PREFIX, TwinScene
from twin.scenes.culling import Culler
from twin.scenes.occlusion import Occlusion, occlusion  # noqa: F401 (re-exported)
from twin.scenes.errors import ImageSizeError


@functools.lru_cache(maxsize=1)
def max_image_side() -> int | None:
    """Return the largest width or height (px) the renderer can draw on this machine.

    MuJoCo renders off-screen into a renderbuffer of the scene's off-screen size
    (``vis.global_.offwidth`` x ``offheight``); a side above the GL driver's
    ``GL_MAX_RENDERBUFFER_SIZE`` (or its largest viewport) leaves that framebuffer incomplete
    and ``mjr_makeContext`` fails (Mesa's llvmpipe reports 16384; GPU drivers often more). The
    limit is asked of a 1 x 1 context of the back end ``MUJOCO_GL`` names, once per process.

    Returns:
        The limit, or None where no GL context can be made (the renderer then reports that
        itself, as it always has).
    """
    try:
        from mujoco import gl_context
        from OpenGL import GL

        context = gl_context.GLContext(1, 1)
    except Exception:  # noqa: BLE001 - no GL here: nothing to check against
        return None
    try:
        context.make_current()
        renderbuffer = int(GL.glGetIntegerv(GL.GL_MAX_RENDERBUFFER_SIZE))
        viewport = min(int(v) for v in GL.glGetIntegerv(GL.GL_MAX_VIEWPORT_DIMS))
    except Exception:  # noqa: BLE001 - a context that cannot answer: nothing to check against
        return None
    finally:
        context.free()
    return min(renderbuffer, viewport)


def check_image_size(width: int, height: int) -> None:
    """Refuse an image size the renderer cannot draw, before a scene is built for it.

    Raises:
        ImageSizeError: For a side below 1 px, or above :func:`max_image_side`, naming the limit.
    """
    if width <= 0 or height <= 0:
        raise ImageSizeError(f"image size must be positive, got {width}x{height}")
    limit = max_image_side()
    if limit is not None and max(width, height) > limit:
        raise ImageSizeError(
            f"image size {width}x{height} is above what the renderer can draw: at most {limit} "
            f"px a side (the GL driver's largest renderbuffer, MUJOCO_GL="
            f"{os.environ.get('MUJOCO_GL', '')!r})")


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

    Leaves out of each image what its view cannot show (:func:`occlusion`).

    Args:
        scene: The scene.
        cull: Whether to leave out what a view cannot show (False draws everything, as MuJoCo
            does; the image is the same).
    """

    def __init__(self, scene: TwinScene, *, cull: bool = True):
        self.scene = scene
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._option = mujoco.MjvOption()
        self._culler = Culler(scene.model, scene.data, enabled=cull)

    @property
    def last_occlusion(self) -> Occlusion:
        """What the last update left out."""
        return self._culler.last_occlusion

    @property
    def last_unseen(self) -> int:
        """How many geoms beside the room the last update left out."""
        return self._culler.last_unseen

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

    def update(self, view: str, width: int, height: int) -> mujoco.Renderer:
        """Update the scene of a view for an image size; return the renderer, ready to render."""
        renderer = self._renderer(width, height)
        camera = camera_name(self.scene, view)

        def update(option: mujoco.MjvOption) -> mujoco.MjvScene:
            renderer.update_scene(self.scene.data, camera=camera, scene_option=option)
            return renderer.scene

        self._culler.update(update, self._option, width, height)
        return renderer

    def render(self, view: str, width: int, height: int, *, segmentation: bool = False,
               depth: bool = False) -> np.ndarray:
        """Render a view as an (H, W, 3) uint8 RGB image (or segmentation / depth)."""
        renderer = self.update(view, width, height)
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
