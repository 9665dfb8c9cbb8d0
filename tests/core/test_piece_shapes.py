"""Tests of twin.core.piece_shapes and twin.core.piece_collision: the pieces' pure geometry."""

from __future__ import annotations

import math

import chess
import numpy as np
import pytest

from twin.config import PIECE_DIMENSIONS
from twin.core import piece_shapes
from twin.core.piece_collision import CollisionPrimitive, piece_collision

EPS = 1e-12


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_the_grip_band_is_within_the_limits(piece_type: int) -> None:
    height, width = PIECE_DIMENSIONS[piece_type]
    band = piece_shapes.grip_band(piece_type)
    assert piece_shapes.MIN_GRIP_RADIUS <= band.radius <= piece_shapes.MAX_GRIP_RADIUS
    assert piece_shapes.base_top(width) < band.z_low < band.z_mid < band.z_high <= height / 2 + EPS


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_collision_primitives_stay_inside_the_spec_height_and_base_width(piece_type: int) -> None:
    height, width = PIECE_DIMENSIONS[piece_type]
    prims = piece_collision(piece_type)
    for prim in prims:
        lo, hi = prim.aabb()
        assert lo[2] >= -EPS and hi[2] <= height + EPS, prim
        assert np.all(np.abs(lo[:2]) <= width / 2 + EPS) and np.all(hi[:2] <= width / 2 + EPS), prim
    # Bottom first: the base disk of the full width on z = 0, then the stem, exactly the band.
    base, stem = prims[:2]
    assert base.kind == "cylinder" and base.size[0] == width / 2
    assert base.pos[2] - base.size[1] == 0.0
    band = piece_shapes.grip_band(piece_type)
    assert stem.kind == "cylinder" and stem.size[0] == band.radius
    assert stem.pos[2] - stem.size[1] == pytest.approx(band.z_low)
    assert stem.pos[2] + stem.size[1] == pytest.approx(band.z_high)
    # The top primitive reaches close to the piece's height.
    assert height - max(p.aabb()[1][2] for p in prims) < 0.005


def test_the_knights_head_box_faces_forward() -> None:
    head = piece_collision(chess.KNIGHT)[-1]
    assert head.kind == "box" and head.pos[1] > 0
    assert head.size[0] == pytest.approx(piece_shapes.KNIGHT_HEAD_THICKNESS
                                         * PIECE_DIMENSIONS[chess.KNIGHT][1] / 2)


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


def test_bounding_boxes_of_each_kind() -> None:
    def box_of(kind: str, size: tuple) -> tuple:  # (min corner, max corner), flat
        lo, hi = CollisionPrimitive(kind, size, (1.0, 2.0, 3.0)).aabb()
        return tuple(lo) + tuple(hi)

    assert box_of("box", (0.1, 0.2, 0.3)) == pytest.approx((0.9, 1.8, 2.7, 1.1, 2.2, 3.3))
    assert box_of("cylinder", (0.1, 0.2, 0.0)) == pytest.approx((0.9, 1.9, 2.8, 1.1, 2.1, 3.2))
    assert box_of("capsule", (0.1, 0.2, 0.0)) == pytest.approx((0.9, 1.9, 2.7, 1.1, 2.1, 3.3))
    assert box_of("sphere", (0.1, 0.0, 0.0)) == pytest.approx((0.9, 1.9, 2.9, 1.1, 2.1, 3.1))
    with pytest.raises(ValueError, match="unknown primitive kind"):
        CollisionPrimitive("cone", (0.1, 0.1, 0.0), (0.0, 0.0, 0.0)).aabb()


def test_names_and_bad_types() -> None:
    names = ["pawn", "knight", "bishop", "rook", "queen", "king"]
    assert [piece_shapes.piece_name(t) for t in chess.PIECE_TYPES] == names
    for bad in (0, 7):
        with pytest.raises(ValueError, match="not a python-chess piece type"):
            piece_shapes.grip_band(bad)
        with pytest.raises(ValueError):
            piece_collision(bad)
    assert math.isclose(piece_shapes.MAX_GRIP_RADIUS, 0.0145)
