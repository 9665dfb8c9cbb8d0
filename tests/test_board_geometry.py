"""Tests of twin.board_geometry: squares, grid points, markers, board and world frames."""

import chess
import numpy as np

from twin import board_geometry, config


def test_square_centres_and_grid():
    assert np.allclose(board_geometry.square_centre_board(chess.A1), [-0.175, -0.175])
    assert np.allclose(board_geometry.square_centre_board(chess.H8), [0.175, 0.175])
    grid = board_geometry.grid_points_board()
    assert grid.shape == (9, 9, 2)
    assert np.allclose(grid[8, 8] - grid[0, 0], [config.PLAYING_AREA] * 2)
    for square in (chess.A1, chess.E4, chess.H8):
        assert board_geometry.square_at_board(board_geometry.square_centre_board(square)) == square
    assert board_geometry.square_at_board(np.array([0.21, 0.0])) is None


def test_board_to_world_round_trip_and_placement():
    pose = config.BoardPose(x=0.02, y=0.41, yaw=np.radians(5), z=0.015)
    pts = np.random.default_rng(0).uniform(-0.2, 0.2, size=(10, 3))
    assert np.allclose(board_geometry.world_to_board(board_geometry.board_to_world(pts, pose), pose), pts)
    default = config.BoardPose()
    near_edge = default.y - config.BOARD_SIZE / 2
    assert np.isclose(near_edge, config.BOARD_NEAR_EDGE_FROM_BASE)
    far_rank = board_geometry.square_centre_world(chess.E8, default)[1] + config.SQUARE_SIZE / 2
    assert far_rank <= config.BOARD_FAR_RANK_LIMIT


def test_markers_sit_in_the_border_at_their_corners():
    centres = board_geometry.marker_centres_board()
    assert set(centres) == set(config.MARKER_IDS.values())
    half_area = config.PLAYING_AREA / 2
    for corner, marker_id in config.MARKER_IDS.items():
        c = board_geometry.marker_corners_board(marker_id)
        assert np.all(np.abs(c[:, :2]).max(axis=1) > half_area)  # off the playing area
        assert np.all(np.abs(c[:, :2]) <= config.BOARD_SIZE / 2)
        a1_side = corner[0] == "a"
        assert (centres[marker_id][0] < 0) == a1_side
        assert (centres[marker_id][1] < 0) == (corner[1] == "1")
