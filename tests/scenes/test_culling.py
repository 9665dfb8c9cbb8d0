"""SceneRenderer leaves out what a view cannot show, and the image stays the same."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from twin.scenes import views
from twin.scenes.builder import UNDER_TABLE_GROUP, build_scene
from twin.scenes.render import Occlusion, SceneRenderer, occlusion

SIZE = (320, 180)


def _differing(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.count_nonzero(np.any(a != b, axis=-1)))


def test_the_room_below_the_table_top_is_its_own_group(start_scene):
    m = start_scene.model
    for name in ("floor", "table_leg0", "table_leg1", "table_leg2", "table_leg3"):
        assert m.geom_group[m.geom(name).id] == UNDER_TABLE_GROUP
    assert m.geom_group[m.geom("table").id] != UNDER_TABLE_GROUP
    # MuJoCo's default option draws the group: renderers other than SceneRenderer are unchanged.
    assert mujoco.MjvOption().geomgroup[UNDER_TABLE_GROUP]


@pytest.mark.parametrize("view", views.VIEWS)
def test_culled_image_equals_the_full_render(start_scene, view):
    with SceneRenderer(start_scene) as culled, SceneRenderer(start_scene, cull=False) as full:
        for kwargs in ({}, {"segmentation": True}):
            a = culled.render(view, *SIZE, **kwargs)
            b = full.render(view, *SIZE, **kwargs)
            assert _differing(a, b) <= a.shape[0] * a.shape[1] // 10_000, (view, kwargs)
        np.testing.assert_array_equal(culled.render(view, *SIZE, depth=True),
                                      full.render(view, *SIZE, depth=True))


def test_what_each_view_leaves_out(start_scene):
    with SceneRenderer(start_scene) as renderer:
        left_out = {}
        for view in views.VIEWS:
            renderer.render(view, *SIZE)
            left_out[view] = renderer.last_occlusion
    # The robot's views look down at the board: the table top fills them.
    for view in ("ready", "hover", "hand", "side_left", "side_right"):
        assert left_out[view] == Occlusion(under_table=True, sky=True)
    # The overview sees the floor beyond the table: the room is drawn.
    assert not left_out["overview"].under_table
    with SceneRenderer(start_scene, cull=False) as renderer:
        renderer.render("ready", *SIZE)
        assert renderer.last_occlusion == Occlusion()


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
        assert _differing(a, full.render("ready", *SIZE)) == 0
