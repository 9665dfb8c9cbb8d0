"""What a view cannot show of the room: the floor and table legs under the table top, the sky.

MuJoCo draws the skybox behind the scene even where the floor hides all of it, and every geom of
a visible group in every pass. :func:`occlusion` says, from an updated scene's camera, when the
table top fills the whole image (nothing wholly below it can show: the room,
:data:`twin.scenes.builder.UNDER_TABLE_GROUP`) and when the table top or the floor fills it (no
skybox shows). Both tests are exact: the image's four corner rays, against the convex top face
or floor rectangle, in MuJoCo's own frustum. :class:`twin.scenes.culling.Culler` acts on them.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from twin.scenes.builder import UNDER_TABLE_GROUP

#: The table-top geom (a box) whose upper face, when it fills an image, hides all below it.
TABLE_GEOM = "table"
#: The floor geom (a finite plane) that, when it fills an image, hides the skybox.
FLOOR_GEOM = "floor"
#: MuJoCo draws a geom as transparent below this alpha (render_gl3.c).
_OPAQUE_ALPHA = 0.995
#: MuJoCo draws the skybox at this fraction of the far clipping distance (render_gl3.c).
_SKYBOX_FAR_FRACTION = 0.70

@dataclass(frozen=True)
class Occlusion:
    """What a view cannot show, so need not be drawn.

    Attributes:
        under_table: The table top fills the image: nothing wholly below it shows.
        sky: The table top or the floor fills the image: no skybox shows.
    """

    under_table: bool = False
    sky: bool = False


def corner_rays(scn: mujoco.MjvScene, width: int,
                height: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Return the eye and the rays through the image's four corners, as ``mjr_render`` projects.

    None for an orthographic or stereo camera (not handled: nothing is left out).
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
    corner = corner_rays(scn, width, height)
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


def under_table_cullable(model: mujoco.MjModel, data: mujoco.MjData) -> bool:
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
