"""Tests of twin.scenes.render: the cameras' intrinsics and extrinsics, off-screen rendering,
what a view leaves out (the image stays the same), the image size limit, PNG and camera records."""

from __future__ import annotations

import json

import cv2
import mujoco
import numpy as np
import pytest

from twin import board_geometry
from twin.assets.board import aruco_dictionary
from twin.errors import OutputError, UnknownViewError
from twin.scenes import views
from twin.scenes.builder import UNDER_TABLE_GROUP
from twin.scenes.errors import ImageSizeError
from twin.scenes.render import (CAMERA_FORMAT, Occlusion, SceneRenderer, camera_record,
                                check_image_size, extrinsics, intrinsics, max_image_side,
                                write_png)

from pinhole import project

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


def test_hover_view_shows_the_four_markers_where_the_camera_model_puts_them(start_scene):
    width, height = 960, 540
    with SceneRenderer(start_scene) as renderer:
        image = renderer.render("hover", width, height)
    detector = cv2.aruco.ArucoDetector(aruco_dictionary())
    corners, ids, _ = detector.detectMarkers(cv2.cvtColor(image, cv2.COLOR_RGB2GRAY))
    assert ids is not None and sorted(ids.ravel().tolist()) == [1, 2, 3, 4]
    K = intrinsics(start_scene, "hover", width, height).matrix()
    T = extrinsics(start_scene, "hover")
    pose = start_scene.config.board_pose
    for marker_corners, marker_id in zip(corners, ids.ravel()):
        truth = project(board_geometry.board_to_world(
            board_geometry.marker_corners_board(int(marker_id)), pose), K, T)
        # Same corner order as OpenCV's, and the intrinsics agree with MuJoCo's projection.
        assert np.abs(marker_corners[0] - truth).max() < 1.5


def test_unknown_view_is_a_typed_error(start_scene):
    with SceneRenderer(start_scene) as renderer, pytest.raises(UnknownViewError, match="nope"):
        renderer.render("nope", 64, 36)


def test_the_renderer_refuses_a_size_above_the_scenes_offscreen_buffer(start_scene):
    off = start_scene.model.vis.global_
    with SceneRenderer(start_scene) as renderer, pytest.raises(ValueError, match="off-screen"):
        renderer.render("ready", off.offwidth + 1, 36)


def test_the_largest_side_is_the_gl_drivers_and_a_larger_one_is_refused():
    limit = max_image_side()
    assert limit is not None and limit >= 4096  # every GL 3 driver allows 4096 at least
    assert max_image_side() is limit  # asked once per process
    check_image_size(limit, 1)
    check_image_size(1, limit)
    for width, height in ((limit + 1, 1), (1, limit + 1)):
        with pytest.raises(ImageSizeError, match=f"at most {limit} px"):
            check_image_size(width, height)
    for width, height in ((0, 10), (10, -1)):
        with pytest.raises(ImageSizeError, match="must be positive"):
            check_image_size(width, height)


def test_a_side_just_above_the_limit_is_what_mujoco_cannot_draw():
    """The limit is the real one: MuJoCo makes a context at it, and fails one pixel above."""
    limit = max_image_side()
    for side, drawable in ((limit, True), (limit + 1, False)):
        model = mujoco.MjModel.from_xml_string(
            f'<mujoco><visual><global offwidth="{side}" offheight="8"/></visual>'
            '<worldbody><geom size=".1"/></worldbody></mujoco>')
        try:
            mujoco.Renderer(model, 8, side).close()
            made = True
        except mujoco.FatalError:
            made = False
        assert made == drawable, side


def test_write_png_round_trips_rgb_and_names_an_unwritable_path(tmp_path):
    rgb = np.zeros((4, 6, 3), np.uint8)
    rgb[..., 0] = 200  # red
    out = write_png(tmp_path / "sub" / "x.png", rgb)
    assert out == tmp_path / "sub" / "x.png"
    np.testing.assert_array_equal(cv2.imread(str(out))[..., ::-1], rgb)
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OutputError, match="cannot write"):
        write_png(blocker / "x.png", rgb)
    assert blocker.read_text() == ""


def test_the_camera_record_is_json_and_agrees_with_the_intrinsics(start_scene):
    record = json.loads(json.dumps(camera_record(start_scene, "hover", 320, 180)))
    assert record["format"] == CAMERA_FORMAT
    assert (record["view"], record["width"], record["height"]) == ("hover", 320, 180)
    np.testing.assert_allclose(record["K"], intrinsics(start_scene, "hover", 320, 180).matrix())
    T = np.array(record["T_world_cam"])
    np.testing.assert_allclose(T, extrinsics(start_scene, "hover"))
    np.testing.assert_allclose(T[:3, :3].T @ T[:3, :3], np.eye(3), atol=1e-9)
    assert T[2, 2] < -0.99  # the hover camera looks straight down (OpenCV z forward)
