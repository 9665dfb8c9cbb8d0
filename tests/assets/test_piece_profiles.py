"""Tests of twin.assets.piece_profiles: the profile, revolution and boolean kernels."""

import math

import chess
import numpy as np
import pytest
import trimesh

from twin.assets import piece_profiles as pp
from twin.config import PIECE_DIMENSIONS
from twin.core.piece_shapes import grip_band


def test_arc_and_quarter_run_between_their_end_points():
    a = pp.arc(0.0, 0.0, 1.0, 2.0, 0.0, math.pi / 2, 5)
    np.testing.assert_allclose(a[[0, -1]], [[1.0, 0.0], [0.0, 2.0]], atol=1e-12)
    for start in ("h", "v"):
        q = pp.quarter((1.0, 3.0), (2.0, 5.0), start)
        assert len(q) == pp.ARC_POINTS
        np.testing.assert_allclose(q[[0, -1]], [[1.0, 3.0], [2.0, 5.0]], atol=1e-12)
    h, v = pp.quarter((1.0, 3.0), (2.0, 5.0), "h"), pp.quarter((1.0, 3.0), (2.0, 5.0), "v")
    assert h[1, 1] == pytest.approx(3.0, abs=0.1) and v[1, 0] == pytest.approx(1.0, abs=0.1)


def test_a_revolved_rectangle_is_a_cylinder_of_its_volume():
    profile = np.array([[0.0, 0.0], [0.01, 0.0], [0.01, 0.02], [0.0, 0.02]])
    mesh = pp.revolve(profile)
    assert mesh.is_watertight and mesh.volume > 0
    n = pp.REVOLVE_SECTIONS  # an inscribed polygon of n sides
    area = 0.5 * n * 0.01 ** 2 * math.sin(2 * math.pi / n)
    assert mesh.volume == pytest.approx(area * 0.02, rel=1e-6)
    lo, hi = mesh.bounds
    np.testing.assert_allclose(hi - lo, [0.02, 0.02, 0.02], atol=1e-12)  # x and y: the diameter


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_the_stem_profile_rises_from_the_axis_to_the_grip_band(piece_type):
    width = PIECE_DIMENSIONS[piece_type][1]
    band, profile = pp.stem(piece_type, width)
    assert band == grip_band(piece_type)
    np.testing.assert_allclose(profile[0], [0.0, 0.0])
    assert profile[:, 0].max() == pytest.approx(width / 2)
    np.testing.assert_allclose(profile[-1], [band.radius, band.z_high])


def test_booleans_and_boxes_are_watertight():
    a = pp.box_between((0, 0, 0), (0.02, 0.02, 0.02))
    b = pp.box_between((0.01, 0, 0), (0.03, 0.02, 0.02))
    assert a.volume == pytest.approx(0.02 ** 3)
    both, less = pp.union([a, b]), pp.difference(a, [b])
    assert both.is_watertight and less.is_watertight
    assert both.volume == pytest.approx(0.03 * 0.02 * 0.02)
    assert less.volume == pytest.approx(0.01 * 0.02 * 0.02)
    assert isinstance(both, trimesh.Trimesh)
