"""Tests of the generated Staunton pieces' meshes (twin.assets.pieces), against their shape."""

from __future__ import annotations

import hashlib
import itertools
import math
import subprocess
import sys
import time
from pathlib import Path

import chess
import numpy as np
import pytest
import trimesh
from shapely.geometry import MultiLineString, Polygon
from shapely.ops import polygonize, unary_union

from twin.assets import pieces
from twin.config import GRIPPER_OPEN_WIDTH, PIECE_DIMENSIONS
from twin.core import piece_shapes
from twin.core.piece_collision import piece_collision

ALL = [chess.PAWN, chess.KNIGHT, chess.BISHOP, chess.ROOK, chess.QUEEN, chess.KING]
MM = 1e-3
REPO = Path(__file__).resolve().parents[2]


def _section(mesh: trimesh.Trimesh, z: float) -> tuple[np.ndarray, list[Polygon]]:
    """Cut the mesh at height z: the segment end points (n, 2) and the closed polygons."""
    segments = trimesh.intersections.mesh_plane(
        mesh, plane_normal=(0, 0, 1), plane_origin=(0, 0, z)
    )
    assert len(segments), f"no section at z={z}"
    xy = segments[:, :, :2]
    polygons = list(polygonize(MultiLineString([tuple(map(tuple, s)) for s in np.round(xy, 12)])))
    return xy.reshape(-1, 2), polygons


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


@pytest.mark.parametrize("piece_type", ALL)
def test_collision_primitives(piece_type):
    height, width = PIECE_DIMENSIONS[piece_type]
    prims = piece_collision(piece_type)
    band = piece_shapes.grip_band(piece_type)
    lo, hi = pieces.piece_mesh(piece_type).bounds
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
