"""Tests of twin.assets.knight: the horse head on a turned base."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.assets import pieces
from twin.assets.knight import build_knight
from twin.config import PIECE_DIMENSIONS
from twin.core import piece_shapes

MM = 1e-3


def test_knight_is_not_rotationally_symmetric_and_faces_plus_y():
    height, _ = PIECE_DIMENSIONS[chess.KNIGHT]
    mesh = pieces.piece_mesh(chess.KNIGHT)
    head = mesh.vertices[mesh.vertices[:, 2] > 0.5 * height]
    extent = np.ptp(head, axis=0)
    assert extent[1] - extent[0] > 3 * MM
    # The nose (the farthest point forward) is on +y, farther out than the back of the head.
    assert head[:, 1].max() > -head[:, 1].min() + 2 * MM
    assert mesh.center_mass[1] > 0.3 * MM
    assert abs(mesh.center_mass[0]) < 1e-5


def test_build_knight_reaches_the_height_it_is_given_in_one_watertight_volume():
    height, width = PIECE_DIMENSIONS[chess.KNIGHT]
    mesh = build_knight(height, width)
    assert mesh.is_watertight and len(mesh.split(only_watertight=False)) == 1
    assert mesh.bounds[1][2] == pytest.approx(height, abs=1e-6)
    assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-9)
    # The head is the silhouette extruded across x, its inset core the thickest part of it.
    head = mesh.vertices[mesh.vertices[:, 2] > piece_shapes.KNIGHT_PLINTH_TOP_Z * height + MM]
    assert np.ptp(head[:, 0]) == pytest.approx(piece_shapes.KNIGHT_CORE_THICKNESS * width)
    taller = build_knight(1.25 * height, width)
    assert taller.bounds[1][2] == pytest.approx(1.25 * height, abs=1e-6)
    np.testing.assert_allclose(pieces.build_piece_mesh(chess.KNIGHT).vertices, mesh.vertices)
