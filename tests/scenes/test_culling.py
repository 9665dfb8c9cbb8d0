"""Tests of twin.scenes.culling: what a view cannot show or shadow is left out, and the image
stays the same."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from twin.scenes.builder import UNDER_TABLE_GROUP, build_scene
from twin.scenes.culling import (CULLED_GROUP, bounding_radii, flat_geoms_below, unseen_geoms,
                                 view_solid)
from twin.scenes.occlusion import Occlusion, occlusion
from twin.scenes.render import SceneRenderer

SIZE = (320, 180)


def _differing(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.count_nonzero(np.any(a != b, axis=-1)))


def _updated(scene, view: str) -> mujoco.Renderer:
    renderer = mujoco.Renderer(scene.model, SIZE[1], SIZE[0])
    renderer.update_scene(scene.data, camera=view)
    return renderer


def _ready_view_unseen(scene, **kwargs) -> set[int]:
    """:func:`unseen_geoms` of the ready view of a scene."""
    renderer = _updated(scene, "ready")
    try:
        solid = view_solid(scene.model, scene.data, renderer.scene, *SIZE)
        return set(unseen_geoms(scene.model, scene.data, renderer.scene, solid, **kwargs))
    finally:
        renderer.close()


def test_a_camera_at_the_horizon_sees_the_room_and_the_sky(start_scene):
    renderer = mujoco.Renderer(start_scene.model, SIZE[1], SIZE[0])
    try:
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = (0.0, 0.3, 0.3)
        cam.distance, cam.elevation, cam.azimuth = 2.0, 5.0, 90.0
        renderer.update_scene(start_scene.data, cam)
        assert occlusion(start_scene.model, start_scene.data, renderer.scene, *SIZE) == Occlusion()
        cam.elevation = -89.0  # straight down from 2 m onto the board: the table fills it
        cam.lookat[:] = (0.0, 0.4, 0.0)
        cam.distance = 0.6
        renderer.update_scene(start_scene.data, cam)
        assert occlusion(start_scene.model, start_scene.data, renderer.scene,
                         *SIZE) == Occlusion(under_table=True, sky=True)
    finally:
        renderer.close()


def test_a_geom_of_the_group_above_the_table_top_turns_the_culling_off():
    def add_lamp(spec: mujoco.MjSpec) -> None:
        spec.worldbody.add_geom(name="lamp", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.03, 0, 0],
                                pos=[0.1, 0.35, 0.05], rgba=[1, 0, 0, 1],
                                group=UNDER_TABLE_GROUP)

    scene = build_scene(extend=add_lamp)
    with SceneRenderer(scene) as culled, SceneRenderer(scene, cull=False) as full:
        a = culled.render("ready", *SIZE)
        assert not culled.last_occlusion.under_table
        assert culled.last_occlusion.sky
        assert culled.last_unseen == 0
        assert _differing(a, full.render("ready", *SIZE)) == 0


def test_the_view_solid_runs_from_the_near_plane_down_to_the_table_top(start_scene):
    renderer = _updated(start_scene, "ready")
    try:
        solid = view_solid(start_scene.model, start_scene.data, renderer.scene, *SIZE)
    finally:
        renderer.close()
    table = start_scene.model.geom("table").id
    top = start_scene.data.geom_xpos[table][2] + start_scene.model.geom_size[table][2]
    eye = start_scene.data.cam("ready").xpos
    assert solid.shape == (8, 3)
    np.testing.assert_allclose(solid[4:, 2], top, atol=1e-9)
    near = np.linalg.norm(solid[:4] - eye, axis=1)
    assert np.all(near < 0.1) and np.all(solid[:4, 2] > top)  # the near plane, at the camera


def test_the_arms_base_is_left_out_and_what_the_view_shows_is_kept(start_scene):
    m = start_scene.model
    unseen = _ready_view_unseen(start_scene)
    names = {m.geom(g).name or m.body(m.geom_bodyid[g]).name for g in unseen}
    assert any("link0" in n for n in names), names  # the base, far behind the camera
    assert m.geom("board").id not in unseen and m.geom("table").id not in unseen
    pawn = next(g for g in range(m.ngeom) if m.geom(g).name.endswith("_visual")
                and m.geom_group[g] != 4)
    assert pawn not in unseen


def test_a_geom_out_of_view_that_shadows_the_board_is_kept():
    def add_caster(spec: mujoco.MjSpec) -> None:
        key = next(light for light in spec.lights if light.name == "key")
        # Between the key light and the board centre, far above the camera's view.
        centre = np.array([0.0, 0.45, 0.0])
        pos = centre + 0.8 * (np.asarray(key.pos) - centre)
        spec.worldbody.add_geom(name="caster", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                size=[0.05, 0, 0], pos=pos.tolist(), rgba=[0.2, 0.2, 0.2, 1])
        # Same height, the far side of the room: neither in view nor on the light's way.
        spec.worldbody.add_geom(name="far", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                size=[0.05, 0, 0], pos=[-3.0, -3.0, pos[2]],
                                rgba=[0.2, 0.2, 0.2, 1])

    scene = build_scene(extend=add_caster)
    m = scene.model
    unseen = _ready_view_unseen(scene)
    assert m.geom("caster").id not in unseen
    assert m.geom("far").id in unseen
    with SceneRenderer(scene) as culled, SceneRenderer(scene, cull=False) as full:
        a = culled.render("ready", *SIZE)
        assert culled.last_unseen > 0
        assert _differing(a, full.render("ready", *SIZE)) <= SIZE[0] * SIZE[1] // 10_000


def test_the_culled_geoms_keep_their_groups(start_scene):
    groups = start_scene.model.geom_group.copy()
    with SceneRenderer(start_scene) as renderer:
        renderer.render("hand", *SIZE)
        assert renderer.last_unseen > 0
    np.testing.assert_array_equal(start_scene.model.geom_group, groups)
    assert not mujoco.MjvOption().geomgroup[CULLED_GROUP]


def test_the_flat_boxes_below_a_height(start_scene):
    m, d = start_scene.model, start_scene.data
    board = m.geom("board").id
    top = d.geom_xpos[board][2] + m.geom_size[board][2]
    below = set(flat_geoms_below(m, d, top))
    assert {board, m.geom("table").id} <= below
    assert not set(flat_geoms_below(m, d, top - 0.001)) & {board}
    pieces = [g for g in range(m.ngeom) if m.geom(g).name.endswith("_visual")]
    assert pieces and not below & set(pieces)


def test_the_bounding_radius_follows_a_geom_resized_after_compiling():
    def add_ball(spec: mujoco.MjSpec) -> None:
        spec.worldbody.add_geom(name="ball", type=mujoco.mjtGeom.mjGEOM_SPHERE,
                                size=[0.01, 0, 0], pos=[0.0, 0.45, 0.1])

    scene = build_scene(extend=add_ball)
    m = scene.model
    ball = m.geom("ball").id
    assert bounding_radii(m)[ball] == pytest.approx(0.01)
    m.geom_size[ball][0] = 0.2  # as the data generator sizes its distractors
    assert bounding_radii(m)[ball] == pytest.approx(0.2)
    assert m.geom_rbound[ball] == pytest.approx(0.01)  # MuJoCo's stays the compiled size
    assert np.isnan(bounding_radii(m)[m.geom("floor").id])  # a plane has no bounding sphere
    box = m.geom("table").id
    assert bounding_radii(m)[box] == pytest.approx(np.linalg.norm(m.geom_size[box]))


def test_the_segmentations_culling_ignores_shadows(start_scene):
    m = start_scene.model
    with_shadows = _ready_view_unseen(start_scene)
    without = _ready_view_unseen(start_scene, shadows=False)
    assert with_shadows < without  # more can be left out where shadows do not matter
    assert m.geom("board").id not in without
