"""Which side of the board the camera stands on, and the board turned (twin.perception.board_side)."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.perception.board_side import near_side, turned, turned_squares
from twin.perception.projection import geometry_from_corners

#: a1, h1, h8, a8 in an image from White's side: rank 1 at the bottom, wider (nearer).
WHITE = np.array([[300.0, 900.0], [1600.0, 900.0], [1350.0, 300.0], [550.0, 300.0]])


def _seen_from(side: int) -> np.ndarray:
    """The corners a1, h1, h8, a8 when the camera stands on ``side`` (the same image points,
    other labels: from Black's side, h8 is bottom left)."""
    return np.roll(WHITE, side, axis=0)


@pytest.mark.parametrize("side", [0, 1, 2, 3])
def test_the_edge_nearest_the_camera_is_found(side):
    assert near_side(geometry_from_corners(_seen_from(side))) == side


def test_from_blacks_side_every_square_maps_to_its_opposite():
    geometry = geometry_from_corners(_seen_from(2))
    view = turned(geometry, 2)
    np.testing.assert_allclose(view.corners_px[0], geometry.corners_px[2])  # turned a1 = h8
    at = turned_squares(geometry, view)
    assert all(at[sq] == 63 - sq for sq in chess.SQUARES)
    assert near_side(view) == 0  # turned, the near edge is rank 1's


def test_from_the_h_files_side_h1_is_the_turned_a1():
    geometry = geometry_from_corners(_seen_from(1))
    at = turned_squares(geometry, turned(geometry, 1))
    assert at[chess.H1] == chess.A1 and at[chess.H8] == chess.H1 and at[chess.A8] == chess.H8
    assert sorted(at.tolist()) == list(range(64))


def test_from_whites_side_nothing_turns():
    geometry = geometry_from_corners(WHITE)
    assert turned(geometry, 0) is geometry
