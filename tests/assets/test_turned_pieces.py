"""Tests of twin.assets.turned_pieces: the pawn, rook, bishop, queen and king meshes."""

from __future__ import annotations

import math

import chess
import numpy as np
import pytest
from shapely.ops import unary_union

from twin.assets import pieces, turned_pieces
from twin.config import PIECE_DIMENSIONS
from twin.core import piece_shapes

from mesh_sections import section as _section

MM = 1e-3
TURNED = {chess.PAWN: turned_pieces.build_pawn, chess.ROOK: turned_pieces.build_rook,
          chess.BISHOP: turned_pieces.build_bishop, chess.QUEEN: turned_pieces.build_queen,
          chess.KING: turned_pieces.build_king}


@pytest.mark.parametrize("piece_type", list(TURNED))
def test_each_builder_is_the_pieces_and_turns_round_the_axis(piece_type):
    height, width = PIECE_DIMENSIONS[piece_type]
    mesh = TURNED[piece_type](height, width)
    assert pieces.BUILDERS[piece_type] is TURNED[piece_type]
    assert mesh.is_watertight
    assert mesh.bounds[1][2] == pytest.approx(height, abs=1e-6)
    # Turned: the grip band's section is a circle about the axis (the pieces' own features,
    # battlements, slit, coronet and cross, sit above it).
    band = piece_shapes.grip_band(piece_type)
    points, polys = _section(mesh, band.z_mid)
    assert len(polys) == 1
    assert np.abs(np.hypot(points[:, 0], points[:, 1]) - band.radius).max() < 0.5 * MM


def test_king_cross_lies_in_xz_plane():
    height, _ = PIECE_DIMENSIONS[chess.KING]
    mesh = pieces.piece_mesh(chess.KING)
    cross = mesh.vertices[mesh.vertices[:, 2] > 0.9 * height]
    extent = np.ptp(cross, axis=0)
    assert extent[0] - extent[1] > 3 * MM
    assert cross[:, 2].max() == pytest.approx(height, abs=1e-6)


def test_rook_has_battlements():
    height, _ = PIECE_DIMENSIONS[chess.ROOK]
    mesh = pieces.piece_mesh(chess.ROOK)
    z = height - 0.5 * piece_shapes.ROOK_NOTCH_DEPTH * height
    _, merlons = _section(mesh, z)
    assert len(merlons) == piece_shapes.ROOK_NOTCH_COUNT
    # Below the notches the wall is a full ring.
    _, ring = _section(mesh, height - 1.2 * piece_shapes.ROOK_NOTCH_DEPTH * height)
    full = unary_union(ring)
    assert sum(p.area for p in merlons) < 0.85 * full.area


def test_bishop_slit_breaks_symmetry():
    height, _ = PIECE_DIMENSIONS[chess.BISHOP]
    mesh = pieces.piece_mesh(chess.BISHOP)
    _, polys = _section(mesh, piece_shapes.BISHOP_SLIT_Z * height)
    shape = unary_union(polys)
    assert shape.convex_hull.area - shape.area > 2 * MM**2
    # The slit is on the front (+y).
    assert mesh.center_mass[1] < 0


def test_queen_coronet():
    height, width = PIECE_DIMENSIONS[chess.QUEEN]
    mesh = pieces.piece_mesh(chess.QUEEN)
    v = mesh.vertices
    crown_r = piece_shapes.QUEEN_CROWN_RADIUS * width / 2
    out = v[(np.hypot(v[:, 0], v[:, 1]) > crown_r + 0.3 * MM) & (v[:, 2] > 0.7 * height)]
    step = 2 * math.pi / piece_shapes.QUEEN_CORONET_COUNT
    sector = np.round(np.arctan2(out[:, 1], out[:, 0]) / step) % piece_shapes.QUEEN_CORONET_COUNT
    sectors = np.unique(sector)
    assert len(sectors) == piece_shapes.QUEEN_CORONET_COUNT
