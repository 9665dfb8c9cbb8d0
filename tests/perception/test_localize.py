"""Board localization (twin.perception.localize) on synthetic hover images: marker pose ->
world -> fit, capture averaging, the checks on missing or inconsistent markers, hand-eye error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hover_board import (INTRINSICS, K, MOVED, NOMINAL, board_texture, hover_camera, render,
                         true_marker_centres)
from twin import board_geometry, config
from twin.errors import BoardNotInViewError, InconsistentMarkersError, MarkersNotFoundError
from twin.perception import localize, markers


@pytest.mark.parametrize("pose", [NOMINAL, MOVED], ids=["nominal", "moved"])
def test_fit_recovers_board_pose(pose):
    T = hover_camera()
    fit = localize.localize_board([render(pose, T)], K, T)
    assert abs(fit.pose.x - pose.x) < 1e-3
    assert abs(fit.pose.y - pose.y) < 1e-3
    assert abs(math.degrees(fit.pose.yaw - pose.yaw)) < 0.1
    assert abs(fit.pose.z - pose.z) < 2e-3
    assert fit.rms_mm < 1.0
    assert sorted(fit.residuals_mm) == [1, 2, 3, 4]
    truth = board_geometry.board_to_world(board_geometry.square_centres_board(), pose)
    assert fit.square_centres_world().shape == (64, 3)
    assert np.abs(fit.square_centres_world() - truth).max() < 1.5e-3
    assert fit.grid_points_world().shape == (9, 9, 3)
    assert np.allclose(fit.corners_world()[0], fit.grid_points_world()[0, 0])
    assert np.allclose(fit.corners_world()[2], fit.grid_points_world()[8, 8])


def test_fit_exact_markers_is_exact_and_handles_large_yaw():
    pose = config.BoardPose(x=0.05, y=0.42, yaw=math.radians(170.0), z=0.02)
    fit = localize.fit_board(true_marker_centres(pose))
    assert fit.rms_mm < 1e-6
    assert math.isclose(fit.pose.x, pose.x, abs_tol=1e-9)
    assert math.isclose(fit.pose.y, pose.y, abs_tol=1e-9)
    assert math.isclose(fit.pose.yaw, pose.yaw, abs_tol=1e-9)
    assert math.isclose(fit.pose.z, pose.z, abs_tol=1e-12)


def test_average_captures_semantics():
    a = {1: np.array([0.0, 0.0, 0.0]), 2: np.array([1.0, 0.0, 0.0])}
    b = {1: np.array([2.0, 0.0, 0.0])}
    avg = localize.average_captures([a, b])
    assert np.allclose(avg[1], [1.0, 0.0, 0.0]) and np.allclose(avg[2], [1.0, 0.0, 0.0])
    assert sorted(localize.average_captures([a, b], require_every=True)) == [1]
    assert localize.average_captures([]) == {}


def test_averaging_captures_reduces_noise():
    T = hover_camera()
    clean = markers.detect_markers(render(MOVED, T))
    truth = true_marker_centres(MOVED)
    rng = np.random.default_rng(0)

    def error(captures: list[dict[int, np.ndarray]]) -> float:
        avg = localize.average_captures(captures)
        return float(np.mean([np.linalg.norm(avg[m] - truth[m]) for m in truth]))

    single, averaged = [], []
    for _ in range(20):
        caps = [
            markers.markers_in_world(localize.add_pixel_noise(clean, 0.3, rng), K, T)
            for _ in range(5)
        ]
        single.append(error(caps[:1]))
        averaged.append(error(caps))
    assert np.mean(averaged) < 0.65 * np.mean(single)


def test_add_pixel_noise_shapes_and_scale():
    rng = np.random.default_rng(1)
    pts = np.zeros((1000, 4, 2))
    noisy = localize.add_pixel_noise(pts, 0.5, rng)
    assert noisy.shape == pts.shape
    assert abs(noisy.std() - 0.5) < 0.02
    d = localize.add_pixel_noise({1: np.zeros((4, 2))}, 0.0, rng)
    assert np.array_equal(d[1], np.zeros((4, 2)))


def test_missing_marker_names_its_id():
    T = hover_camera()
    image = render(NOMINAL, T, board_texture(skip=(2,)))
    with pytest.raises(MarkersNotFoundError, match=r"2 \(h1\)"):
        localize.localize_board([image], K, T)


def test_markers_moved_apart_are_inconsistent():
    T = hover_camera()
    texture = board_texture(offsets={2: (0.015, 0.0), 3: (0.015, 0.0)})
    with pytest.raises(InconsistentMarkersError, match="distances"):
        localize.localize_board([render(NOMINAL, T, texture)], K, T)


def test_marker_heights_and_rms_are_checked():
    centres = true_marker_centres(NOMINAL)
    high = dict(centres)
    high[3] = centres[3] + np.array([0.0, 0.0, 0.02])
    with pytest.raises(InconsistentMarkersError, match="heights.*id 3"):
        localize.fit_board(high)
    skewed = dict(centres)
    skewed[1] = centres[1] + np.array([0.008, 0.0, 0.0])
    with pytest.raises(InconsistentMarkersError, match="rms"):
        localize.fit_board(skewed, rms_tol_mm=1.0)


def test_blank_image_is_not_a_board_view():
    T = hover_camera()
    blank = np.full((INTRINSICS.height, INTRINSICS.width, 3), 128, np.uint8)
    assert markers.detect_markers(blank) == {}
    with pytest.raises(BoardNotInViewError):
        localize.localize_board([blank], K, T)


def test_board_partly_outside_the_image_is_not_in_view():
    T = hover_camera(dx=0.35)  # camera moved aside: the a-file markers leave the image
    image = render(NOMINAL, T)
    assert 0 < len(markers.detect_markers(image)) < 4
    with pytest.raises(MarkersNotFoundError):
        localize.localize_board([image], K, T)
    with pytest.raises(BoardNotInViewError):
        localize.localize_board([image], K, T, expected_pose=NOMINAL)
    with pytest.raises(BoardNotInViewError):
        localize.require_board_in_view(NOMINAL, K, T, INTRINSICS.width, INTRINSICS.height)
    localize.require_board_in_view(NOMINAL, K, hover_camera(), INTRINSICS.width, INTRINSICS.height)


def test_inject_hand_eye_error_identity_and_composition():
    T = hover_camera()
    assert np.allclose(localize.inject_hand_eye_error(T, np.zeros(3), np.zeros(3)), T)
    Tp = localize.inject_hand_eye_error(T, [0.01, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert np.allclose(Tp[:3, 3] - T[:3, 3], T[:3, 0] * 0.01)
    Tr = localize.inject_hand_eye_error(T, np.zeros(3), [0.0, 0.0, 90.0])
    assert np.allclose(Tr[:3, 0], T[:3, 1])  # optical x turned onto optical y


@pytest.mark.parametrize(
    "translation, rotation_deg, expected_mm",
    [
        ((0.005, 0.0, 0.0), (0.0, 0.0, 0.0), 5.0),
        ((0.0, -0.004, 0.0), (0.0, 0.0, 0.0), 4.0),
        ((0.0, 0.0, 0.0), (0.5, 0.0, 0.0), config.HOVER_CAMERA_HEIGHT * math.radians(0.5) * 1e3),
        ((0.0, 0.0, 0.0), (0.0, -0.3, 0.0), config.HOVER_CAMERA_HEIGHT * math.radians(0.3) * 1e3),
    ],
)
def test_hand_eye_error_gives_expected_square_error(translation, rotation_deg, expected_mm):
    T = hover_camera()
    image = render(MOVED, T)
    believed = localize.inject_hand_eye_error(T, translation, rotation_deg)
    fit = localize.localize_board([image], K, believed)
    truth = board_geometry.board_to_world(board_geometry.square_centres_board(), MOVED)
    err_mm = np.linalg.norm((fit.square_centres_world() - truth)[:, :2], axis=1) * 1e3
    assert abs(err_mm.mean() - expected_mm) < 0.1 * expected_mm + 0.3
