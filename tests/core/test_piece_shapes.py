"""Tests of twin.core.piece_shapes: the pieces' proportions, grip bands and silhouette."""

from __future__ import annotations

import math

import chess
import numpy as np
import pytest

from twin.config import PIECE_DIMENSIONS
from twin.core import piece_shapes
from twin.core.piece_collision import piece_collision

EPS = 1e-12


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_the_grip_band_is_within_the_limits(piece_type: int) -> None:
    height, width = PIECE_DIMENSIONS[piece_type]
    band = piece_shapes.grip_band(piece_type)
    assert piece_shapes.MIN_GRIP_RADIUS <= band.radius <= piece_shapes.MAX_GRIP_RADIUS
    assert piece_shapes.base_top(width) < band.z_low < band.z_mid < band.z_high <= height / 2 + EPS






def test_the_knight_silhouette_spans_the_head_to_the_piece_height() -> None:
    height, width = PIECE_DIMENSIONS[chess.KNIGHT]
    points = piece_shapes.knight_silhouette(height, width)
    n = len(piece_shapes.KNIGHT_SILHOUETTE) * 2 ** piece_shapes.KNIGHT_SMOOTHING_ITERATIONS
    assert points.shape == (n, 2)
    assert points[:, 1].max() == pytest.approx(height)
    assert points[:, 1].min() >= piece_shapes.KNIGHT_HEAD_BOTTOM_Z * height - EPS
    assert points[:, 0].max() > -points[:, 0].min()  # the nose (+y) reaches further than the mane


def test_chaikin_cuts_every_corner() -> None:
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    cut = piece_shapes.chaikin(square)
    assert cut.shape == (8, 2)
    np.testing.assert_allclose(cut[:2], [[0.25, 0.0], [0.75, 0.0]])




def test_names_and_bad_types() -> None:
    names = ["pawn", "knight", "bishop", "rook", "queen", "king"]
    assert [piece_shapes.piece_name(t) for t in chess.PIECE_TYPES] == names
    for bad in (0, 7):
        with pytest.raises(ValueError, match="not a python-chess piece type"):
            piece_shapes.grip_band(bad)
        with pytest.raises(ValueError):
            piece_collision(bad)
    assert math.isclose(piece_shapes.MAX_GRIP_RADIUS, 0.0145)
