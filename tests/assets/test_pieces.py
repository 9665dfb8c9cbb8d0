"""Tests of twin.assets.pieces: the Staunton pieces' meshes, their size, cache and materials."""

from __future__ import annotations

import hashlib
import itertools
import subprocess
import sys
import time
from pathlib import Path

import chess
import numpy as np
import pytest
import trimesh

from twin.assets import pieces
from twin.config import GRIPPER_OPEN_WIDTH, PIECE_DIMENSIONS
from twin.core import piece_shapes

from mesh_sections import section as _section

ALL = [chess.PAWN, chess.KNIGHT, chess.BISHOP, chess.ROOK, chess.QUEEN, chess.KING]
MM = 1e-3
REPO = Path(__file__).resolve().parents[2]


def _digest(mesh: trimesh.Trimesh) -> str:
    return hashlib.sha256(mesh.vertices.tobytes() + mesh.faces.tobytes()).hexdigest()


@pytest.mark.parametrize("piece_type", ALL)
def test_dimensions_match_config(piece_type):
    height, width = pieces.measure_mesh(pieces.piece_mesh(piece_type))
    want_h, want_w = PIECE_DIMENSIONS[piece_type]
    assert abs(height - want_h) < 1 * MM
    assert abs(width - want_w) < 1 * MM
    # What the module aims for.
    assert abs(height - want_h) < 0.1 * MM
    assert abs(width - want_w) < 0.1 * MM


@pytest.mark.parametrize("piece_type", ALL)
def test_frame_base_on_z0_centred(piece_type):
    mesh = pieces.piece_mesh(piece_type)
    lo, hi = mesh.bounds
    assert lo[2] == pytest.approx(0.0, abs=1e-9)
    width = PIECE_DIMENSIONS[piece_type][1]
    # The base disk fixes the xy bounds: centred at the origin.
    np.testing.assert_allclose(lo[:2], [-width / 2, -width / 2], atol=1e-6)
    np.testing.assert_allclose(hi[:2], [width / 2, width / 2], atol=1e-6)
    # The bottom is flat: a full disk of the base width at z = 0.
    bottom = mesh.vertices[np.abs(mesh.vertices[:, 2]) < 1e-9]
    assert np.hypot(bottom[:, 0], bottom[:, 1]).max() == pytest.approx(width / 2, abs=1e-6)


@pytest.mark.parametrize("piece_type", ALL)
def test_watertight_single_volume(piece_type):
    mesh = pieces.piece_mesh(piece_type)
    assert mesh.is_watertight
    assert mesh.is_winding_consistent
    assert mesh.is_volume
    assert mesh.volume > 0
    assert len(mesh.split(only_watertight=False)) == 1


@pytest.mark.parametrize("piece_type", ALL)
def test_face_count_in_range(piece_type):
    assert 500 <= len(pieces.piece_mesh(piece_type).faces) <= 8000


def test_deterministic_and_cached_copies():
    for piece_type in ALL:
        a, b = pieces.piece_mesh(piece_type), pieces.piece_mesh(piece_type)
        fresh = pieces.build_piece_mesh(piece_type)
        assert a is not b
        np.testing.assert_array_equal(a.vertices, b.vertices)
        np.testing.assert_array_equal(a.faces, b.faces)
        np.testing.assert_array_equal(a.vertices, fresh.vertices)
        np.testing.assert_array_equal(a.faces, fresh.faces)
    # Mutating a returned mesh leaves the cache alone.
    mesh = pieces.piece_mesh(chess.KING)
    mesh.apply_translation((1.0, 2.0, 3.0))
    assert pieces.piece_mesh(chess.KING).bounds[0][2] == pytest.approx(0.0, abs=1e-9)


def test_deterministic_across_processes():
    code = (
        "import hashlib, chess\n"
        "from twin.assets import pieces\n"
        "for t in range(1, 7):\n"
        "    m = pieces.piece_mesh(t)\n"
        "    print(hashlib.sha256(m.vertices.tobytes() + m.faces.tobytes()).hexdigest())\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    ).stdout.split()
    assert out == [_digest(pieces.piece_mesh(t)) for t in range(1, 7)]


def test_build_is_fast():
    start = time.perf_counter()
    for piece_type in ALL:
        pieces.build_piece_mesh(piece_type)
    assert time.perf_counter() - start < 2.0












@pytest.mark.parametrize("piece_type", ALL)
def test_grip_band_fits_gripper_and_matches_mesh(piece_type):
    band = piece_shapes.grip_band(piece_type)
    mesh = pieces.piece_mesh(piece_type)
    assert 12 * MM - 1e-9 <= 2 * band.radius <= GRIPPER_OPEN_WIDTH - 6 * MM
    assert 0 < band.z_low < band.z_high < PIECE_DIMENSIONS[piece_type][0]
    assert band.z_high - band.z_low > 5 * MM
    for z in np.linspace(band.z_low + 1e-5, band.z_high - 1e-5, 5):
        points, polys = _section(mesh, z)
        assert len(polys) == 1
        assert np.abs(np.hypot(points[:, 0], points[:, 1]) - band.radius).max() < 0.5 * MM
    # From the band up, everything fits between the open fingers (king, queen: above the flange).
    above = mesh.vertices[mesh.vertices[:, 2] >= band.z_low]
    assert np.hypot(above[:, 0], above[:, 1]).max() < GRIPPER_OPEN_WIDTH / 2 - 1 * MM
    assert band.z_low > piece_shapes.BASE_DISK_HEIGHT * PIECE_DIMENSIONS[piece_type][1]




def test_pieces_are_distinguishable_by_volume():
    volumes = {t: pieces.piece_mesh(t).volume for t in ALL}
    for a, b in itertools.combinations(ALL, 2):
        assert abs(volumes[a] - volumes[b]) > 0.05 * max(volumes[a], volumes[b]), (a, b)


def test_measure_mesh_on_a_cylinder():
    cyl = trimesh.creation.cylinder(radius=0.01, height=0.05, sections=64)
    cyl.apply_translation((0, 0, 0.025))
    height, width = pieces.measure_mesh(cyl)
    assert height == pytest.approx(0.05)
    assert width == pytest.approx(0.02)


def test_materials():
    assert set(pieces.PIECE_MATERIALS) == {chess.WHITE, chess.BLACK}
    white, black = pieces.PIECE_MATERIALS[chess.WHITE], pieces.PIECE_MATERIALS[chess.BLACK]
    for mat in (white, black):
        assert len(mat.rgba) == 4 and all(0 <= c <= 1 for c in mat.rgba) and mat.rgba[3] == 1
        assert 0 < mat.specular <= 0.5 and 0 <= mat.shininess <= 1 and 0 <= mat.reflectance <= 0.2
    assert white.name != black.name
    assert sum(white.rgba[:3]) > 2 * sum(black.rgba[:3])
    with pytest.raises(AttributeError):
        white.rgba = (0, 0, 0, 1)  # frozen


def test_bad_type():
    with pytest.raises(ValueError):
        pieces.piece_mesh(0)
