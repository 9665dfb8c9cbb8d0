"""What a view cannot show, so need not be drawn: MuJoCo culls nothing itself.

MuJoCo draws every geom of a visible group in every pass (the shadow map, the lit pass, the
shadowed light's pass), and the skybox behind the scene even where the floor hides all of it.
With a software rasterizer each full-screen layer costs tens of ms at 1080p and every mesh
costs its vertices in every pass, seen or not. :class:`Culler` leaves out, per update:

* the room below the table top (floor and table legs,
  :data:`twin.scenes.builder.UNDER_TABLE_GROUP`) when the table top fills the whole image, and
  the skybox when the table top or the floor fills it (:func:`twin.scenes.occlusion.occlusion`);
* once the table top fills the image, every geom that can neither show in the view nor shadow
  what it shows (:func:`unseen_geoms`): all that shows lies in the frustum between the near
  plane and the table top (a convex solid, :func:`view_solid`), and all that can shadow it lies
  in the convex hull of that solid and each shadow-casting light (a directional light: the
  solid swept towards the light). A geom whose bounding sphere, grown by
  :data:`SHADOW_MARGIN`, lies wholly outside that hull is left out: for the robot's views,
  most of the arm's links, a third of a frame's triangles.

The image stays the same; the one exception is a rare pixel at a silhouette where the shadow
map's depth test flips once the floor no longer writes to it.
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial import ConvexHull, QhullError

from twin.scenes.builder import UNDER_TABLE_GROUP
from twin.scenes.occlusion import (TABLE_GEOM, Occlusion, corner_rays, occlusion,
                                   under_table_cullable)

#: Geom group a left-out geom is moved to while the scene is updated (no option shows it).
CULLED_GROUP = 5
#: Growth (m) of a geom's bounding sphere before the shadow test: the shadow map is sampled per
#: texel (about 5 mm at the key light's distance) and filtered over a few texels.
SHADOW_MARGIN = 0.05
#: How far (m) the view's solid is swept towards a directional light.
_DIRECTIONAL_SWEEP = 20.0


def _table_hits(eye: np.ndarray, rays: np.ndarray, centre: np.ndarray,
                normal: np.ndarray) -> np.ndarray:
    """Return the ray parameters at which the corner rays meet the table-top plane."""
    return float(np.dot(eye - centre, normal)) / -(rays @ normal)


def view_solid(model: mujoco.MjModel, data: mujoco.MjData, scn: mujoco.MjvScene, width: int,
               height: int) -> np.ndarray | None:
    """Return the 8 corners of the solid that holds all a view can show, or None.

    That solid is the frustum between the near plane and the table top's plane; it holds all
    the view shows when the table top fills the image (:func:`occlusion`), which the caller
    checks. None for a camera :func:`twin.scenes.occlusion.corner_rays` does not handle, or a
    scene without the table.
    """
    corner = corner_rays(scn, width, height)
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, TABLE_GEOM)
    if corner is None or table < 0:
        return None
    eye, rays = corner
    xmat = data.geom_xmat[table].reshape(3, 3)
    top = data.geom_xpos[table] + model.geom_size[table][2] * xmat[:, 2]
    t = _table_hits(eye, rays, top, xmat[:, 2])
    if np.any(t <= 1.0):
        return None
    return np.vstack([eye + rays, eye + t[:, None] * rays])


def _shadow_hull(solid: np.ndarray, scn: mujoco.MjvScene, shadows: bool) -> ConvexHull | None:
    points = [solid]
    for i in range(scn.nlight if shadows else 0):
        light = scn.lights[i]
        if not light.castshadow:
            continue
        if light.type == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL:
            direction = np.asarray(light.dir, dtype=float)
            points.append(solid - _DIRECTIONAL_SWEEP * direction / np.linalg.norm(direction))
        else:
            points.append(np.asarray(light.pos, dtype=float)[None])
    try:
        return ConvexHull(np.vstack(points))
    except QhullError:
        return None


def bounding_radii(model: mujoco.MjModel) -> np.ndarray:
    """Radius (m) of a sphere about each geom's frame that holds it, from its current size.

    Computed from ``geom_size`` for the primitives, since a caller may resize a geom after
    compiling (the data generator's distractors) and ``geom_rbound`` keeps the compiled size;
    a mesh keeps its compiled ``geom_rbound``. NaN for a plane (no bounding sphere).
    """
    G = mujoco.mjtGeom
    kind, size = model.geom_type, model.geom_size
    radius = model.geom_rbound.astype(float)
    radius[kind == G.mjGEOM_SPHERE] = size[kind == G.mjGEOM_SPHERE, 0]
    capsule = kind == G.mjGEOM_CAPSULE
    radius[capsule] = size[capsule, 0] + size[capsule, 1]
    cylinder = kind == G.mjGEOM_CYLINDER
    radius[cylinder] = np.hypot(size[cylinder, 0], size[cylinder, 1])
    box = kind == G.mjGEOM_BOX
    radius[box] = np.linalg.norm(size[box], axis=1)
    ellipsoid = kind == G.mjGEOM_ELLIPSOID
    radius[ellipsoid] = size[ellipsoid].max(axis=1)
    radius[(kind == G.mjGEOM_PLANE) | (radius <= 0.0)] = np.nan
    return radius


def unseen_geoms(model: mujoco.MjModel, data: mujoco.MjData, scn: mujoco.MjvScene,
                 solid: np.ndarray, *, shadows: bool = True,
                 option: mujoco.MjvOption | None = None) -> list[int]:
    """Return the drawn geoms that can neither show in a view nor cast a shadow into it.

    Args:
        model: The model.
        data: Its data (geom poses), as the scene was updated from.
        scn: The scene, updated for the view (its lights).
        solid: :func:`view_solid` of the view (the table top fills the image).
        shadows: False: the geoms that cannot show, shadows aside (for a segmentation, which
            has no lights).
        option: The option the scene is drawn with (its geom groups; MuJoCo's default if None).
    """
    margin = SHADOW_MARGIN if shadows else 0.0
    hull = _shadow_hull(solid, scn, shadows)
    if hull is None:
        return []
    groups = np.asarray((option or mujoco.MjvOption()).geomgroup, dtype=bool)
    drawn = groups[np.clip(model.geom_group, 0, len(groups) - 1)]
    drawn &= (model.geom_group >= 0) & (model.geom_group < len(groups))
    # How far each geom's centre lies beyond the hull's farthest face plane (outward normals).
    beyond = (hull.equations[:, :3] @ data.geom_xpos.T + hull.equations[:, 3:]).max(axis=0)
    with np.errstate(invalid="ignore"):
        out = drawn & (beyond > bounding_radii(model) + margin)  # NaN radius (plane): kept
    return np.flatnonzero(out).tolist()


def update_without(model: mujoco.MjModel, geoms: list[int], update,
                   option: mujoco.MjvOption) -> mujoco.MjvScene:
    """Update a scene through ``update(option)`` with some geoms left out (their groups kept)."""
    groups = model.geom_group[geoms].copy()
    model.geom_group[geoms] = CULLED_GROUP
    try:
        return update(option)
    finally:
        model.geom_group[geoms] = groups


def flat_geoms_below(model: mujoco.MjModel, data: mujoco.MjData, z: float) -> list[int]:
    """Return the boxes lying flat whose top face is at or below height ``z`` (world, m).

    Seen from above ``z``, such a geom hides nothing that stands at or above ``z``: a
    segmentation of what stands there (the pieces on the board, the robot) is the same without it.
    """
    flat = np.abs(np.abs(data.geom_xmat[:, 8]) - 1.0) < 1e-9  # the box's z axis is vertical
    top = data.geom_xpos[:, 2] + model.geom_size[:, 2]
    out = (model.geom_type == mujoco.mjtGeom.mjGEOM_BOX) & flat & (top <= z + 1e-9)
    return np.flatnonzero(out).tolist()


class Culler:
    """Updates a scene for a view and leaves out what the view cannot show (module docstring).

    One per scene; :class:`twin.scenes.render.SceneRenderer` and the data generator's renderer
    both update through it.

    Args:
        model: The model.
        data: Its data.
        enabled: False draws everything, as MuJoCo does (the image is the same).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, *, enabled: bool = True):
        self.model = model
        self.data = data
        self.enabled = enabled
        self._room_cullable = enabled and under_table_cullable(model, data)
        #: What the last update left out, and the geoms it left out beside the room.
        self.last_occlusion = Occlusion()
        self.unseen: list[int] = []
        #: The geoms of the last update's view that cannot show in it, shadows aside (what a
        #: segmentation of the view can leave out; empty when the room was drawn).
        self.outside: list[int] = []

    @property
    def last_unseen(self) -> int:
        """How many geoms beside the room the last update left out."""
        return len(self.unseen)

    def update(self, update, option: mujoco.MjvOption, width: int, height: int) -> mujoco.MjvScene:
        """Update a scene through ``update(option) -> MjvScene`` (which fixes the camera).

        Returns the updated scene with the skybox flag set; :attr:`last_occlusion` and
        :attr:`unseen` say what was left out.
        """
        self.unseen, self.outside = [], []
        if self._room_cullable and option.geomgroup[UNDER_TABLE_GROUP]:
            if option.geomgroup[CULLED_GROUP]:
                raise ValueError(f"the option shows geom group {CULLED_GROUP}, which the culling "
                                 "uses to leave geoms out")
            # The camera does not depend on the groups: update without the room, test, and
            # update again with it if the table top does not fill the image after all.
            no_room = mujoco.MjvOption()
            no_room.geomgroup[:] = option.geomgroup
            no_room.geomgroup[UNDER_TABLE_GROUP] = 0
            scn = update(no_room)
            hidden = occlusion(self.model, self.data, scn, width, height)
            if hidden.under_table:
                solid = view_solid(self.model, self.data, scn, width, height)
                unseen = [] if solid is None else unseen_geoms(self.model, self.data, scn, solid,
                                                               option=no_room)
                self.outside = [] if solid is None else unseen_geoms(
                    self.model, self.data, scn, solid, shadows=False, option=no_room)
                if unseen:
                    scn = update_without(self.model, unseen, update, no_room)
                self.last_occlusion, self.unseen = hidden, unseen
                scn.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = False
                return scn
        scn = update(option)
        hidden = (Occlusion(sky=occlusion(self.model, self.data, scn, width, height).sky)
                  if self.enabled else Occlusion())
        scn.flags[mujoco.mjtRndFlag.mjRND_SKYBOX] = not hidden.sky
        self.last_occlusion = hidden
        return scn
