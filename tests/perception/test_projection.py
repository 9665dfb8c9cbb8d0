"""Projection geometry: pinhole, back-projection, board image geometry, MuJoCo camera frames."""

from __future__ import annotations

import math

import chess
import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from twin import board_geometry, config
from twin.core import transforms
from twin.errors import BoardNotInViewError
from twin.perception import projection

INTRINSICS = config.CameraIntrinsics(width=1280, height=720)
K = INTRINSICS.matrix()
POSE = config.BoardPose(x=0.02, y=0.385, yaw=math.radians(3.0))


def hover() -> np.ndarray:
    nominal = config.BoardPose()
    eye = [nominal.x, nominal.y, nominal.z + config.HOVER_CAMERA_HEIGHT]
    return transforms.look_at_opencv(eye, [nominal.x, nominal.y, nominal.z], up=(0.0, 1.0, 0.0))


def ready() -> np.ndarray:
    return transforms.look_at_opencv(config.READY_CAMERA_POSITION, config.READY_CAMERA_TARGET)


def test_transform_helpers():
    T = ready()
    assert np.allclose(T[:3, :3].T @ T[:3, :3], np.eye(3))
    assert math.isclose(np.linalg.det(T[:3, :3]), 1.0)
    assert np.allclose(transforms.invert_transform(T) @ T, np.eye(4))
    with pytest.raises(ValueError):
        transforms.look_at_opencv([0, 0, 1], [0, 0, 0])  # straight down with the default up


@pytest.mark.parametrize("camera", [hover, ready])
def test_project_points_matches_opencv(camera):
    T = camera()
    pts = board_geometry.board_to_world(board_geometry.grid_points_board(), POSE).reshape(-1, 3)
    T_cam_world = transforms.invert_transform(T)
    rvec, _ = cv2.Rodrigues(T_cam_world[:3, :3])
    ref, _ = cv2.projectPoints(pts, rvec, T_cam_world[:3, 3], K, None)
    assert np.allclose(projection.project_points(pts, K, T), ref.reshape(-1, 2), atol=1e-9)


def test_optical_axis_hits_principal_point_and_in_front():
    T = hover()
    target = T[:3, 3] + 0.5 * T[:3, 2]
    assert np.allclose(projection.project_points(target, K, T), [INTRINSICS.cx, INTRINSICS.cy])
    behind = T[:3, 3] - 0.5 * T[:3, 2]
    mask = projection.in_front(np.stack([target, behind]), T)
    assert mask.tolist() == [True, False]


@pytest.mark.parametrize("camera", [hover, ready])
def test_round_trip_onto_board_plane(camera):
    T = camera()
    rng = np.random.default_rng(0)
    xy = rng.uniform(-0.2, 0.2, size=(50, 2))
    px = projection.project_points(board_geometry.board_to_world(xy, POSE), K, T)
    back = projection.back_project_to_board(px, K, T, POSE)
    assert np.allclose(back, xy, atol=1e-9)
    world = projection.back_project_to_plane(px, K, T, POSE.z)
    assert np.allclose(world[:, 2], POSE.z)


def test_back_projection_behind_camera_is_nan():
    T = hover()
    above = projection.back_project_to_plane(np.array([640.0, 360.0]), K, T, T[2, 3] + 1.0)
    assert np.all(np.isnan(above))


def test_hover_view_orientation():
    geo = projection.project_board(config.BoardPose(), K, hover())
    a1, h1, h8, a8 = geo.corners_px
    assert a1[0] < h1[0] and a8[0] < h8[0]  # a-file on the left
    assert a8[1] < a1[1] and h8[1] < h1[1]  # rank 8 at the top
    assert geo.inside_image(INTRINSICS.width, INTRINSICS.height, include_markers=True)


def test_project_board_shapes_and_orders():
    T = ready()
    geo = projection.project_board(POSE, K, T)
    assert geo.grid_px.shape == (9, 9, 2)
    assert geo.corners_px.shape == (4, 2)
    assert geo.squares_px.shape == (64, 4, 2)
    assert sorted(geo.markers_px) == [1, 2, 3, 4]
    assert geo.all_in_front
    assert np.allclose(geo.corners_px, geo.grid_px[[0, 8, 8, 0], [0, 0, 8, 8]])
    e4 = chess.E4
    f, r = chess.square_file(e4), chess.square_rank(e4)
    expected = geo.grid_px[[f, f + 1, f + 1, f], [r, r, r + 1, r + 1]]
    assert np.allclose(geo.squares_px[e4], expected)
    centre = projection.project_points(board_geometry.square_centre_world(e4, POSE), K, T)
    H = cv2.getPerspectiveTransform(
        board_geometry.playing_area_corners_board().astype(np.float32),
        geo.corners_px.astype(np.float32),
    )
    mapped = cv2.perspectiveTransform(
        board_geometry.square_centre_board(e4).reshape(1, 1, 2), H
    ).reshape(2)
    assert np.allclose(mapped, centre, atol=1e-3)


def test_project_board_accepts_a_fit_like_object():
    class Fit:
        pose = POSE

    a = projection.project_board(Fit(), K, hover())
    b = projection.project_board(POSE, K, hover())
    assert np.array_equal(a.grid_px, b.grid_px)


@pytest.mark.parametrize("size_px, margin_px", [(400, 0), (400, 50), (800, 100)])
def test_homography_to_top_view(size_px, margin_px):
    geo = projection.project_board(POSE, K, ready())
    H = geo.homography_to_top_view(size_px, margin_px)
    top = cv2.perspectiveTransform(geo.grid_px.reshape(-1, 1, 2), H).reshape(9, 9, 2)
    sq = size_px / 8
    # grid [i, j]: file line i -> column, rank line j -> row (rank 8 at the top).
    i, j = np.meshgrid(np.arange(9), np.arange(9), indexing="ij")
    assert np.allclose(top[..., 0], margin_px + i * sq, atol=1e-3)
    assert np.allclose(top[..., 1], margin_px + (8 - j) * sq, atol=1e-3)
    assert projection.top_view_side(size_px, margin_px) == size_px + 2 * margin_px


def test_warp_to_top_view_round_trip():
    geo = projection.project_board(POSE, K, hover())
    size, margin = 400, 50
    side = projection.top_view_side(size, margin)
    pattern = np.zeros((side, side), np.uint8)
    pattern[margin : margin + 50, margin : margin + 50] = 255  # a8
    H = geo.homography_to_top_view(size, margin)
    camera = cv2.warpPerspective(pattern, np.linalg.inv(H), (INTRINSICS.width, INTRINSICS.height))
    back = geo.warp_to_top_view(camera, size, margin)
    assert back.shape == (side, side)
    assert back[margin + 10 : margin + 40, margin + 10 : margin + 40].min() > 200
    assert back[margin + 60 : margin + 90, margin + 60 : margin + 90].max() < 50
    a8_centre = geo.squares_px[chess.A8].mean(axis=0).round().astype(int)
    assert camera[a8_centre[1], a8_centre[0]] > 200


def test_board_outside_image():
    T = hover()
    T[0, 3] += 0.4
    geo = projection.project_board(config.BoardPose(), K, T)
    assert not geo.inside_image(INTRINSICS.width, INTRINSICS.height)
    flipped = transforms.look_at_opencv([0, 0.4, 0.6], [0, 0.4, 1.2], up=(0, 1, 0))  # looking up
    geo = projection.project_board(config.BoardPose(), K, flipped)
    assert not geo.all_in_front
    assert not geo.inside_image(INTRINSICS.width, INTRINSICS.height)


def test_mujoco_camera_conventions():
    # A MuJoCo camera with the identity frame looks along world -z with world +y up in the image.
    xpos = np.array([0.0, 0.4, 0.615])
    T = projection.T_from_mujoco_camera(xpos, np.eye(3).ravel())
    assert np.allclose(T[:3, 0], [1, 0, 0])  # x the same
    assert np.allclose(T[:3, 1], [0, -1, 0])  # y flipped: image down = world -y
    assert np.allclose(T[:3, 2], [0, 0, -1])  # z flipped: optical axis = world -z
    assert np.allclose(T[:3, 3], xpos)
    below = xpos - [0, 0, 0.6]
    assert np.allclose(projection.project_points(below, K, T), [INTRINSICS.cx, INTRINSICS.cy])
    up_px = projection.project_points(below + [0, 0.1, 0], K, T)
    right_px = projection.project_points(below + [0.1, 0, 0], K, T)
    assert up_px[1] < INTRINSICS.cy and right_px[0] > INTRINSICS.cx
    # Same as the hover camera built by look_at.
    assert np.allclose(T[:3, :3], hover()[:3, :3])


def test_mujoco_camera_round_trip():
    R = Rotation.from_euler("zyx", [20, -35, 110], degrees=True).as_matrix()
    xpos = np.array([0.1, 0.2, 0.3])
    T = projection.T_from_mujoco_camera(xpos, R)
    back_pos, back_mat = projection.mujoco_camera_from_T(T)
    assert np.allclose(back_pos, xpos) and np.allclose(back_mat, R)
    # The MuJoCo camera's -z axis is the optical axis.
    assert np.allclose(T[:3, 2], -R[:, 2])


def test_geometry_from_corners_matches_the_projection():
    K = np.array([[900.0, 0, 640], [0, 900, 360], [0, 0, 1]])
    T = transforms.look_at_opencv(np.array([0.05, 0.1, 0.6]), np.array([0.0, 0.4, 0.0]))
    pose = config.BoardPose(x=0.0, y=0.4, yaw=0.1)
    truth = projection.project_board(pose, K, T)
    mine = projection.geometry_from_corners(truth.corners_px)
    np.testing.assert_allclose(mine.grid_px, truth.grid_px, atol=1e-6)
    np.testing.assert_allclose(mine.squares_px, truth.squares_px, atol=1e-6)
    with pytest.raises(ValueError):
        projection.geometry_from_corners(np.zeros((3, 2)))


def test_squares_outside_the_image_are_counted_by_their_centres():
    geo = projection.project_board(POSE, K, ready())
    assert geo.inside_image(INTRINSICS.width, INTRINSICS.height)
    assert geo.squares_outside_image(INTRINSICS.width, INTRINSICS.height) == []
    assert projection.require_squares_in_image(geo, INTRINSICS.width, INTRINSICS.height,
                                               "here") is geo
    # Crop the image's width at the e-file's centre line: files e-h (32 squares) fall outside.
    centres_x = geo.squares_px.mean(axis=1)[:, 0]
    files = np.array([chess.square_file(sq) for sq in chess.SQUARES])
    cut = int(np.floor(centres_x[files == 4].min()))
    assert centres_x[files == 3].max() < cut - 0.5  # the two files' centres apart in the image
    outside = geo.squares_outside_image(cut, INTRINSICS.height)
    assert sorted(chess.square_file(sq) for sq in outside) == sorted([4, 5, 6, 7] * 8)
    with pytest.raises(BoardNotInViewError,
                       match=rf"^--corners: 32 of 64 squares \(e1, f1, g1, h1, \.\.\.\) lie "
                             rf"outside the {cut}x{INTRINSICS.height} image; the playing-area "
                             rf"corners are at a1 \("):
        projection.require_squares_in_image(geo, cut, INTRINSICS.height, "--corners")


def test_corners_far_outside_or_a_board_behind_the_camera_are_refused():
    far = projection.geometry_from_corners(np.array([[-5000.0, 9000], [8000, 9000], [8000, -4000],
                                                     [-5000, -4000]]))
    assert len(far.squares_outside_image(INTRINSICS.width, INTRINSICS.height)) > 48
    with pytest.raises(BoardNotInViewError, match="lie outside the 1280x720 image"):
        projection.require_squares_in_image(far, INTRINSICS.width, INTRINSICS.height, "--corners")
    behind = projection.project_board(
        config.BoardPose(), K, transforms.look_at_opencv([0, 0.4, 0.6], [0, 0.4, 1.2], up=(0, 1, 0)))
    assert behind.squares_outside_image(INTRINSICS.width, INTRINSICS.height) == list(range(64))
    with pytest.raises(BoardNotInViewError, match="behind the camera"):
        projection.require_squares_in_image(behind, INTRINSICS.width, INTRINSICS.height, "pose")
