"""Off-screen rendering of a scene's named views, and the cameras' intrinsics and extrinsics.

MuJoCo picks its GL back end from ``MUJOCO_GL``; :mod:`twin` sets it to ``egl`` when unset, so
the same code renders with Mesa's software EGL on a server and with the GPU's EGL on a GPU node.

MuJoCo culls nothing: every geom of a visible group is drawn in every pass (the shadow map, the
lit pass, the shadowed light's pass), and the skybox is drawn behind the scene even where the
floor hides all of it. With a software rasterizer each full-screen layer costs tens of ms at
1080p, hidden or not. :class:`SceneRenderer` therefore leaves out what a view provably cannot
show (:func:`occlusion`): the room below the table top (floor and table legs,
:data:`twin.scenes.builder.UNDER_TABLE_GROUP`) when the table top fills the whole image, and the
skybox when the table top or the floor fills it. Both tests are exact (the image's four corner
rays, against the convex top face or floor rectangle, in MuJoCo's own frustum), so the image is
the same; the one exception is a rare pixel at a silhouette where the shadow map's depth test
flips once the floor no longer writes to it.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from pathlib import Path

import cv2
import mujoco
import numpy as np

from twin import config
from twin.assets import robot
from twin.errors import OutputError, UnknownViewError
from twin.scenes import views
from twin.scenes.builder import PANDA_PREFIX, UNDER_TABLE_GROUP, TwinScene
from twin.scenes.errors import ImageSizeError

#: The table-top geom (a box) whose upper face, when it fills an image, hides all below it.
TABLE_GEOM = "table"
#: The floor geom (a finite plane) that, when it fills an image, hides the skybox.
FLOOR_GEOM = "floor"
#: MuJoCo draws a geom as transparent below this alpha (render_gl3.c).
_OPAQUE_ALPHA = 0.995
#: MuJoCo draws the skybox at this fraction of the far clipping distance (render_gl3.c).
_SKYBOX_FAR_FRACTION = 0.70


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


@dataclass(frozen=True)
class Occlusion:
    """What a view cannot show, so need not be drawn.

    Attributes:
        under_table: The table top fills the image: nothing wholly below it shows.
        sky: The table top or the floor fills the image: no skybox shows.
    """

    under_table: bool = False
    sky: bool = False


def _corner_rays(scn: mujoco.MjvScene, width: int, height: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Return the eye and the rays through the image's four corners, as ``mjr_render`` projects.

    None for an orthographic or stereo camera (not handled: nothing is culled).
    """
    if scn.stereo != mujoco.mjtStereo.mjSTEREO_NONE:
        return None
    cam = scn.camera[0]
    if cam.orthographic:
        return None
    forward = np.asarray(cam.forward, dtype=float)
    up = np.asarray(cam.up, dtype=float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    half = cam.frustum_width or 0.5 * width / height * (cam.frustum_top - cam.frustum_bottom)
    xs = (cam.frustum_center - half, cam.frustum_center + half)
    ys = (cam.frustum_bottom, cam.frustum_top)
    rays = np.array([cam.frustum_near * forward + x * right + y * up for x in xs for y in ys])
    return np.asarray(cam.pos, dtype=float), rays


def _fills(eye: np.ndarray, rays: np.ndarray, centre: np.ndarray, xmat: np.ndarray,
           half: np.ndarray, max_dist: float) -> bool:
    """Whether every ray hits the rectangle (centre, axes xmat[:, :2], half sizes) from its front.

    The rays span the image (each reaches the near clipping plane at parameter 1); the set of rays
    that hit a convex rectangle is convex, so the four corners hitting it beyond the near plane
    and nearer than ``max_dist`` means every pixel does.
    """
    normal = xmat[:, 2]
    height = float(np.dot(eye - centre, normal))
    if height <= 0.0:
        return False
    along = rays @ normal
    if np.any(along >= 0.0):
        return False
    t = height / -along
    hits = eye + t[:, None] * rays
    local = (hits - centre) @ xmat[:, :2]
    inside = np.all(np.abs(local) <= half, axis=1)
    return bool(np.all(inside) and np.all(t > 1.0)
                and np.all(t * np.linalg.norm(rays, axis=1) < max_dist))


def _scene_rgba_alpha(scn: mujoco.MjvScene, geom_id: int) -> float | None:
    """Return the alpha a geom is drawn with, or None if the scene does not draw it."""
    for i in range(scn.ngeom):
        g = scn.geoms[i]
        if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.objid == geom_id:
            return float(g.rgba[3])
    return None


def occlusion(model: mujoco.MjModel, data: mujoco.MjData, scn: mujoco.MjvScene, width: int,
              height: int) -> Occlusion:
    """Return what the view of an updated scene cannot show (see the module docstring).

    Args:
        model: The model.
        data: Its data (geom poses), as the scene was updated from.
        scn: The scene, updated for the view (its camera and geoms).
        width: Image width (px), for the aspect ratio.
        height: Image height (px).
    """
    corner = _corner_rays(scn, width, height)
    if corner is None:
        return Occlusion()
    eye, rays = corner
    skybox = _SKYBOX_FAR_FRACTION * scn.camera[0].frustum_far
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    if table >= 0 and model.geom_type[table] == mujoco.mjtGeom.mjGEOM_BOX:
        alpha = _scene_rgba_alpha(scn, table)
        if alpha is not None and alpha >= _OPAQUE_ALPHA:
            xmat = data.geom_xmat[table].reshape(3, 3)
            size = model.geom_size[table]
            top = data.geom_xpos[table] + size[2] * xmat[:, 2]
            if _fills(eye, rays, top, xmat, size[:2], skybox):
                return Occlusion(under_table=True, sky=True)
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, FLOOR_GEOM)
    if floor >= 0 and model.geom_type[floor] == mujoco.mjtGeom.mjGEOM_PLANE:
        size = model.geom_size[floor]
        alpha = _scene_rgba_alpha(scn, floor)
        if size[0] > 0 and size[1] > 0 and alpha is not None and alpha >= _OPAQUE_ALPHA:
            xmat = data.geom_xmat[floor].reshape(3, 3)
            if _fills(eye, rays, data.geom_xpos[floor], xmat, size[:2], skybox):
                return Occlusion(sky=True)
    return Occlusion()


def _under_table_cullable(model: mujoco.MjModel, data: mujoco.MjData) -> bool:
    """Whether every geom of UNDER_TABLE_GROUP is static and wholly below the table top."""
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    if table < 0:
        return False
    xmat = data.geom_xmat[table].reshape(3, 3)
    if not np.allclose(xmat[:, 2], (0.0, 0.0, 1.0)):
        return False
    top = data.geom_xpos[table][2] + model.geom_size[table][2]
    for g in np.flatnonzero(model.geom_group == UNDER_TABLE_GROUP):
        if model.body_weldid[model.geom_bodyid[g]] != 0:  # moves: not a part of the room
            return False
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
            gz = data.geom_xmat[g].reshape(3, 3)[:, 2]
            if not (np.allclose(gz, (0.0, 0.0, 1.0)) and data.geom_xpos[g][2] < top):
                return False
        elif data.geom_xpos[g][2] + model.geom_rbound[g] >= top:
            return False
    return True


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
        self.cull = cull
        self._option = mujoco.MjvOption()
        self._option_no_room = mujoco.MjvOption()
        self._option_no_room.geomgroup[UNDER_TABLE_GROUP] = 0
        self._room_cullable = _under_table_cullable(scene.model, scene.data)
        #: What the last update left out.
        self.last_occlusion = Occlusion()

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
        data = self.scene.data
        hidden = Occlusion()
        if self.cull and self._room_cullable and self._option.geomgroup[UNDER_TABLE_GROUP]:
            # The camera does not depend on the groups: update without the room, test, and
            # update again with it if the table top does not fill the image after all.
            renderer.update_scene(data, camera=camera, scene_option=self._option_no_room)
            hidden = occlusion(self.scene.model, data, renderer.scene, width, height)
            if hidden.under_table:
                self.last_occlusion = hidden
                renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = False
                return renderer
        renderer.update_scene(data, camera=camera, scene_option=self._option)
        if self.cull:
            hidden = Occlusion(sky=occlusion(self.scene.model, data, renderer.scene, width,
                                             height).sky)
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = not hidden.sky
        self.last_occlusion = hidden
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
