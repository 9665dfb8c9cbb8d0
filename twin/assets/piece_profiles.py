"""Kernels of the piece meshes: turned (r, z) profiles, their revolution, booleans and boxes.

The tessellation (how many sections a revolved profile has, how many points an arc) and the
building blocks every piece mesh is made of (:mod:`twin.assets.turned_pieces`,
:mod:`twin.assets.knight`): ellipse arcs, collars and balls in a profile, the common base from the
axis up to the grip stem, the revolution about z, and the ``manifold`` booleans that keep every
mesh watertight. The proportions are those of :mod:`twin.core.piece_shapes`.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from twin.core.piece_shapes import (
    BASE_BEAD_OUTER,
    BASE_BEAD_RADIUS,
    BASE_BEVEL,
    BASE_DISK_HEIGHT,
    GripBand,
    grip_band,
)

# --------------------------------------------------------------------------------------------
# Tessellation
# --------------------------------------------------------------------------------------------
#: Sections of every revolved profile (a multiple of 4, so the x and y extents equal the diameter).
REVOLVE_SECTIONS = 32
#: Points on a quarter of an ellipse / circle in a profile.
ARC_POINTS = 6
#: Points on a full ball's half profile (bottom join to top).
BALL_POINTS = 9
#: Icosphere subdivisions of the queen's coronet balls.
CORONET_BALL_SUBDIVISIONS = 1
#: Boolean engine (gives watertight results).
BOOLEAN_ENGINE = "manifold"


# -------------------------------------------------------------------------------- profiles
def arc(cr: float, cz: float, ar: float, az: float, t0: float, t1: float, n: int) -> np.ndarray:
    """Points of an ellipse arc r = cr + ar cos t, z = cz + az sin t, t from t0 to t1 (radians)."""
    t = np.linspace(t0, t1, n)
    return np.column_stack((cr + ar * np.cos(t), cz + az * np.sin(t)))


def quarter(p0: tuple[float, float], p1: tuple[float, float], start: str) -> np.ndarray:
    """Quarter ellipse from p0 to p1, tangent at p0 horizontal (``'h'``) or vertical (``'v'``)."""
    (r0, z0), (r1, z1) = p0, p1
    t = np.linspace(0.0, math.pi / 2, ARC_POINTS)
    if start == "h":
        return np.column_stack((r0 + (r1 - r0) * np.sin(t), z1 + (z0 - z1) * np.cos(t)))
    return np.column_stack((r1 + (r0 - r1) * np.cos(t), z0 + (z1 - z0) * np.sin(t)))


def half_round(r_inner: float, r_outer: float, z_bottom: float, z_top: float) -> np.ndarray:
    """A collar: a ledge out from r_inner, a half-round edge reaching r_outer, back to r_inner."""
    half = (z_top - z_bottom) / 2
    edge = arc(r_outer - half, z_bottom + half, half, half, -math.pi / 2, math.pi / 2, ARC_POINTS)
    return np.vstack(([[r_inner, z_bottom]], edge, [[r_inner, z_top]]))


def ball_top(radius: float, z_top: float, r_join: float) -> np.ndarray:
    """A ball ending on the axis at z_top, from the point on it at radius r_join."""
    t0 = -math.acos(min(r_join / radius, 1.0))
    return arc(0.0, z_top - radius, radius, radius, t0, math.pi / 2, BALL_POINTS)


def base_profile(width: float, band: GripBand) -> np.ndarray:
    """Profile from the axis at z = 0 over the base disk and its bead, up the cove to the stem."""
    base_r = width / 2
    disk_h = BASE_DISK_HEIGHT * width
    bevel = BASE_BEVEL * width
    bead_r = BASE_BEAD_RADIUS * width
    bead_c = BASE_BEAD_OUTER * base_r - bead_r
    corner = arc(base_r - bevel, disk_h - bevel, bevel, bevel, 0.0, math.pi / 2, ARC_POINTS)
    bead = arc(bead_c, disk_h, bead_r, bead_r, 0.0, math.pi / 2, ARC_POINTS)
    cove = quarter((bead_c, disk_h + bead_r), (band.radius, band.z_low), "h")
    return np.vstack(([[0.0, 0.0], [base_r, 0.0]], corner, [[bead_c + bead_r, disk_h]], bead, cove))


def revolve(profile: np.ndarray) -> trimesh.Trimesh:
    """Revolve an (r, z) profile (from the axis, round, back to the axis) about z."""
    points = _dedupe(np.asarray(profile, dtype=float))
    mesh = trimesh.creation.revolve(points, sections=REVOLVE_SECTIONS)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


def _dedupe(points: np.ndarray) -> np.ndarray:
    """Drop consecutive duplicate points."""
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-9
    return points[keep]


def stem(piece_type: int, width: float) -> tuple[GripBand, np.ndarray]:
    """The band and the profile from the axis at z = 0 to the top of the grip stem."""
    band = grip_band(piece_type)
    profile = np.vstack((base_profile(width, band), [[band.radius, band.z_high]]))
    return band, profile


# -------------------------------------------------------------------------------- booleans
def union(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """Boolean union of meshes."""
    return trimesh.boolean.union(meshes, engine=BOOLEAN_ENGINE)


def difference(mesh: trimesh.Trimesh, cutters: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    """Boolean difference: a mesh less the cutters."""
    return trimesh.boolean.difference([mesh, *cutters], engine=BOOLEAN_ENGINE)


def box_between(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> trimesh.Trimesh:
    """Axis-aligned box between two corners."""
    lo_a, hi_a = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return trimesh.creation.box(
        extents=hi_a - lo_a, transform=trimesh.transformations.translation_matrix((lo_a + hi_a) / 2)
    )
