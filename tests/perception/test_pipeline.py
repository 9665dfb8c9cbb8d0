"""Board localization on rendered MuJoCo scenes (:mod:`twin.perception.pipeline` and its scene,
:mod:`twin.perception.localization_scene`): markers, fit, projection into other views, errors.

Renders real scenes (software EGL on a CPU: each scene is built once per module and rendered at
1280x720 or less). Figures checked against the simulator's ground truth. (The ``twin localize``
command: test_perception_commands.py; the scene itself: test_localization_scene.py.)
"""

from __future__ import annotations

import json
import math

import mujoco
import numpy as np
import pytest

from twin import board_geometry, config
from twin.errors import BoardNotInViewError, InconsistentMarkersError, MarkersNotFoundError
from twin.perception import markers, pipeline, projection
from twin.perception.hand_eye import HandEyeError
from twin.perception.localization_errors import square_errors
from twin.perception.localization_scene import (CameraSettings, build_localization_scene,
                                                set_arm_pose, true_board_pose, view_geometry)
from twin.scenes.lights import SceneLights
from twin.scenes.render import SceneRenderer, extrinsics, intrinsics
from twin.scenes.sensor import auto_exposure

pytestmark = pytest.mark.slow

W, H = 1280, 720
CAMERA = CameraSettings(width=W, height=H)
MOVED = config.BoardPose(
    x=config.BoardPose().x + 0.02,
    y=config.BoardPose().y - 0.01,
    yaw=math.radians(4.0),
    z=config.BoardPose().z,
)


@pytest.fixture(scope="module")
def hover():
    """The default scene with the arm in the hover pose, a renderer and an exposed hover image."""
    scene = build_localization_scene(camera=CAMERA)
    renderer = SceneRenderer(scene)
    lights = SceneLights(scene)
    exposure = auto_exposure(renderer, "hover", lights)
    image = renderer.render("hover", W, H)
    lights.restore()
    yield scene, renderer, image, exposure
    renderer.close()


def _true_marker_corners(scene, view: str, width: int, height: int) -> dict[int, np.ndarray]:
    K = intrinsics(scene, view, width, height).matrix()
    T = extrinsics(scene, view)
    pose = true_board_pose(scene)
    return {
        mid: projection.project_points(
            board_geometry.board_to_world(board_geometry.marker_corners_board(mid), pose), K, T
        )
        for mid in markers.BOARD_MARKER_IDS
    }


def test_markers_detected_where_the_true_camera_projects_them(hover):
    scene, _, image, exposure = hover
    assert 0.2 < exposure < 4.0  # auto exposure meters the view and settles in its range
    found = markers.detect_markers(image)
    assert sorted(found) == [1, 2, 3, 4]
    truth = _true_marker_corners(scene, "hover", W, H)
    diffs = np.stack([found[mid] - truth[mid] for mid in found])  # (4, 4, 2)
    assert np.abs(diffs).max() < 1.0
    # The pinhole convention (principal point at (W - 1) / 2, (H - 1) / 2 in OpenCV's pixel
    # centres) matches MuJoCo's: a half-pixel slip would shift every corner by 0.5 px.
    assert np.abs(diffs.reshape(-1, 2).mean(axis=0)).max() < 0.1


def test_captures_differ_and_repeat_with_the_seed(hover):
    scene, renderer, _, exposure = hover
    camera = CameraSettings(width=320, height=180)
    lights = SceneLights(scene)
    try:
        a = pipeline.capture_images(renderer, "hover", 2, camera, np.random.default_rng(1),
                                    lights, exposure)
        b = pipeline.capture_images(renderer, "hover", 2, camera, np.random.default_rng(1),
                                    lights, exposure)
    finally:
        lights.restore()
    assert not np.array_equal(a[0], a[1])
    assert np.abs(a[0].astype(int) - a[1].astype(int)).mean() > 0.5
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_fit_recovers_a_moved_and_turned_board():
    scene = build_localization_scene(board_pose=MOVED, camera=CAMERA)
    result = pipeline.localize_in_scene(scene, captures=3, camera=CAMERA,
                                        rng=np.random.default_rng(2))
    fitted = result.fit.pose
    assert result.markers_seen == [[1, 2, 3, 4]] * 3
    assert fitted.x == pytest.approx(MOVED.x, abs=1e-3)
    assert fitted.y == pytest.approx(MOVED.y, abs=1e-3)
    assert math.degrees(fitted.yaw - MOVED.yaw) == pytest.approx(0.0, abs=0.2)
    # Height comes from the marker depth (their apparent size); it is the weakest coordinate.
    assert fitted.z == pytest.approx(MOVED.z, abs=3e-3)
    assert result.errors.xy_mm.max() < 1.0
    assert result.errors.max_mm < 3.0
    centres = result.fit.square_centres_world()
    truth = board_geometry.board_to_world(board_geometry.square_centres_board(), MOVED)
    assert np.linalg.norm(centres - truth, axis=1).max() < 3e-3
    data = json.loads(json.dumps(result.to_dict()))
    assert data["square_error"]["max_mm"] == pytest.approx(result.errors.max_mm)

    # An injected hand-eye error moves the board by about as much (vertical camera: a 5 mm
    # shift along the optical x axis is a 5 mm shift of the board along world x).
    K = intrinsics(scene, "hover", W, H).matrix()
    T = extrinsics(scene, "hover")
    shifted = pipeline.localize_detections(
        result.detections, K, HandEyeError((0.005, 0.0, 0.0)).apply(T))
    assert (shifted.pose.x - fitted.x) * 1e3 == pytest.approx(5.0, abs=0.1)
    turned = pipeline.localize_detections(
        result.detections, K, HandEyeError(rotation_deg=(0.0, 1.0, 0.0)).apply(T))
    err = square_errors(turned, result.true_pose)
    assert 5.0 < err.mean_mm < 20.0  # 1 deg at 0.6 m is about 10 mm


def test_fitted_grid_lands_on_the_board_in_the_ready_view(hover):
    scene, renderer, _, _ = hover
    result = pipeline.localize_in_scene(scene, captures=2, camera=CAMERA, renderer=renderer,
                                        rng=np.random.default_rng(3))
    w, h = 960, 540
    set_arm_pose(scene, "ready")
    lights = SceneLights(scene)
    try:
        exposure = auto_exposure(renderer, "ready", lights)
        (image,) = pipeline.capture_images(renderer, "ready", 1, CameraSettings(w, h),
                                           np.random.default_rng(4), lights, exposure)
    finally:
        lights.restore()
        set_arm_pose(scene, "hover")
    fitted = view_geometry(scene, result.fit, "ready", w, h)
    true = view_geometry(scene, result.true_pose, "ready", w, h)
    assert np.abs(fitted.corners_px - true.corners_px).max() < 3.0
    assert np.abs(fitted.grid_px - true.grid_px).max() < 3.0
    # ... and on the rendered board: the markers the ready view sees (the gripper's finger may
    # hide part of the right side) are where the fitted board puts them.
    seen = markers.detect_markers(image)
    assert len(seen) >= 2
    for mid, corners in seen.items():
        assert np.abs(corners - fitted.markers_px[mid]).max() < 3.0
    # The same geometry through the pure entry point.
    same = projection.board_geometry_in_view(
        result.fit, intrinsics(scene, "ready", w, h), extrinsics(scene, "ready"))
    np.testing.assert_allclose(same.squares_px, fitted.squares_px)


def test_covered_marker_raises_markers_not_found(hover):
    scene, renderer, _, _ = hover
    joint = scene.model.joint("piece_reserve_Q0_free")
    adr = int(joint.qposadr[0])
    saved = scene.data.qpos[adr:adr + 7].copy()
    a1 = board_geometry.board_to_world(
        board_geometry.marker_centres_board()[config.MARKER_IDS["a1"]],
        true_board_pose(scene))
    scene.data.qpos[adr:adr + 3] = a1  # a spare queen stands on the a1 marker
    mujoco.mj_forward(scene.model, scene.data)
    try:
        with pytest.raises(MarkersNotFoundError, match=r"id 1 \(a1\)"):
            pipeline.localize_in_scene(scene, captures=1, camera=CAMERA, renderer=renderer)
    finally:
        scene.data.qpos[adr:adr + 7] = saved
        mujoco.mj_forward(scene.model, scene.data)


def test_marker_out_of_view_raises_markers_not_found():
    # Moved 6 cm away from the robot and turned 8 deg: the h8 corner leaves the hover view.
    pose = config.BoardPose(x=0.0, y=config.BoardPose().y + 0.06, yaw=math.radians(8.0))
    scene = build_localization_scene(board_pose=pose, camera=CAMERA)
    with pytest.raises(MarkersNotFoundError, match=r"id 3 \(h8\)"):
        pipeline.localize_in_scene(scene, captures=1, camera=CAMERA)


def test_camera_looking_away_raises_board_not_in_view(hover):
    scene, renderer, _, _ = hover
    cam = scene.model.camera("hover")
    saved = cam.quat.copy()
    cam.quat[:] = [math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0]  # to the horizon
    try:
        with pytest.raises(BoardNotInViewError):
            pipeline.localize_in_scene(scene, captures=1, camera=CAMERA, renderer=renderer)
        with pytest.raises(BoardNotInViewError):
            view_geometry(scene, config.BoardPose(), "hover", W, H)
    finally:
        cam.quat[:] = saved
        mujoco.mj_forward(scene.model, scene.data)


def test_inconsistent_markers_raise(hover):
    scene, _, image, _ = hover
    found = markers.detect_markers(image)
    K = intrinsics(scene, "hover", W, H).matrix()
    T = extrinsics(scene, "hover")
    pipeline.localize_detections([found], K, T)  # consistent as rendered
    bad = dict(found)
    bad[3] = found[3] + np.array([25.0, 0.0])  # marker 3 seen 2 cm from where it is
    with pytest.raises(InconsistentMarkersError):
        pipeline.localize_detections([bad], K, T)
