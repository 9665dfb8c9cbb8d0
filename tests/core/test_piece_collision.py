"""Tests of twin.core.piece_collision: the pieces' collision primitives."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.config import PIECE_DIMENSIONS
from twin.core import piece_shapes
from twin.core.piece_collision import CollisionPrimitive, piece_collision

ALL = [chess.PAWN, chess.KNIGHT, chess.BISHOP, chess.ROOK, chess.QUEEN, chess.KING]
EPS = 1e-12
MM = 1e-3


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


@pytest.mark.parametrize("piece_type", ALL)
def test_collision_primitives(piece_type):
    from twin.assets import pieces

    height, width = PIECE_DIMENSIONS[piece_type]
    prims = piece_collision(piece_type)
    band = piece_shapes.grip_band(piece_type)
    lo, hi = pieces.piece_mesh(piece_type).bounds  # the mesh (twin.assets.pieces) encloses them
    assert len(prims) >= 3
    for prim in prims:
        assert prim.kind in {"cylinder", "box", "sphere", "capsule"}
        assert len(prim.size) == 3 and len(prim.pos) == 3
        assert all(s >= 0 for s in prim.size) and prim.size[0] > 0
        p_lo, p_hi = prim.aabb()
        assert np.all(p_lo >= lo - 0.5 * MM) and np.all(p_hi <= hi + 0.5 * MM)
    base = prims[0]
    assert base.kind == "cylinder"
    assert base.size[0] == pytest.approx(width / 2)
    assert base.pos[2] - base.size[1] == pytest.approx(0.0, abs=1e-12)
    assert 1 * MM < 2 * base.size[1] < 6 * MM
    stems = [
        p
        for p in prims
        if p.kind == "cylinder"
        and p.size[0] == pytest.approx(band.radius)
        and p.pos[2] - p.size[1] == pytest.approx(band.z_low)
        and p.pos[2] + p.size[1] == pytest.approx(band.z_high)
    ]
    assert len(stems) == 1
    top = max(p.aabb()[1][2] for p in prims)
    assert abs(top - height) < 5 * MM
