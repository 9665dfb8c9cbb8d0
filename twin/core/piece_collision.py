"""Collision primitives of the pieces: MuJoCo-style cylinders, boxes, spheres and capsules.

Pure geometry from the pieces' proportions (:mod:`twin.core.piece_shapes`), no MuJoCo: the physics
(:mod:`twin.scenes.builder`) adds them as geoms, and the grasp geometry
(:mod:`twin.core.grasp_geometry`) reads where the fingers touch. Every piece has a base disk of the
full base width, the grip stem (exactly the grip band) and two or three primitives for the upper
body, all in the piece frame (the base on z = 0, the axis along +z, front along +y).
"""

from __future__ import annotations

from dataclasses import dataclass

import chess
import numpy as np

from twin.config import PIECE_DIMENSIONS
from twin.core.piece_shapes import (
    BASE_DISK_HEIGHT,
    BISHOP_BALL_RADIUS,
    BISHOP_MITRE_BOTTOM_Z,
    BISHOP_MITRE_RADIUS,
    BISHOP_MITRE_TIP_Z,
    BISHOP_NECK_RADIUS,
    KING_CROSS_ARM_HALF_SPAN,
    KING_CROSS_HALF_THICKNESS,
    KING_CROWN_RADIUS,
    KING_NECK_RADIUS,
    KING_RIM_TOP_Z,
    KNIGHT_HEAD_THICKNESS,
    KNIGHT_PLINTH_RADIUS,
    KNIGHT_PLINTH_TOP_Z,
    PAWN_BALL_RADIUS,
    PAWN_WAIST_RADIUS,
    QUEEN_BALL_RADIUS,
    QUEEN_CROWN_RADIUS,
    QUEEN_CROWN_Z,
    QUEEN_NECK_RADIUS,
    ROOK_TOWER_RADIUS,
    ROOK_TOWER_Z,
    GripBand,
    check_piece_type,
    grip_band,
    knight_silhouette,
)


@dataclass(frozen=True)
class CollisionPrimitive:
    """One MuJoCo collision geom of a piece, in the piece frame (no rotation).

    Attributes:
        kind: ``'cylinder'``, ``'box'``, ``'sphere'`` or ``'capsule'``.
        size: MuJoCo ``size``: cylinder / capsule (radius, half-length, 0); box half-sizes;
            sphere (radius, 0, 0). Metres.
        pos: Centre in metres.
    """

    kind: str
    size: tuple[float, float, float]
    pos: tuple[float, float, float]

    def aabb(self) -> tuple[np.ndarray, np.ndarray]:
        """Return the (min, max) corners of the primitive's axis-aligned bounding box."""
        pos = np.asarray(self.pos, dtype=float)
        if self.kind == "box":
            half = np.asarray(self.size, dtype=float)
        elif self.kind == "cylinder":
            half = np.array([self.size[0], self.size[0], self.size[1]])
        elif self.kind == "capsule":
            half = np.array([self.size[0], self.size[0], self.size[1] + self.size[0]])
        elif self.kind == "sphere":
            half = np.full(3, self.size[0])
        else:
            raise ValueError(f"unknown primitive kind {self.kind!r}")
        return pos - half, pos + half


def piece_collision(piece_type: int) -> list[CollisionPrimitive]:
    """Return collision primitives of a piece: base disk, grip stem, and the upper body.

    The base disk has the full base width and its bottom on z = 0; the stem cylinder is exactly
    the grip band; two or three primitives approximate the upper body, the top one reaching close
    to the piece height.

    Args:
        piece_type: python-chess piece type.

    Returns:
        The primitives, bottom first.
    """
    check_piece_type(piece_type)
    height, width = PIECE_DIMENSIONS[piece_type]
    band = grip_band(piece_type)
    disk_half = BASE_DISK_HEIGHT * width / 2
    prims = [
        CollisionPrimitive("cylinder", (width / 2, disk_half, 0.0), (0.0, 0.0, disk_half)),
        _cylinder(band.radius, band.z_low, band.z_high),
    ]
    return prims + _UPPER_COLLISION[piece_type](height, width, band)


def _cylinder(radius: float, z_low: float, z_high: float) -> CollisionPrimitive:
    half = (z_high - z_low) / 2
    return CollisionPrimitive("cylinder", (radius, half, 0.0), (0.0, 0.0, z_low + half))


def _pawn_upper(height: float, width: float, band: GripBand) -> list[CollisionPrimitive]:
    base_r = width / 2
    ball_r = PAWN_BALL_RADIUS * base_r
    body = _cylinder(PAWN_WAIST_RADIUS * base_r, band.z_high, height - ball_r)
    return [body, CollisionPrimitive("sphere", (ball_r, 0.0, 0.0), (0.0, 0.0, height - ball_r))]


def _rook_upper(height: float, width: float, band: GripBand) -> list[CollisionPrimitive]:
    base_r = width / 2
    flare_r = 0.5 * (band.radius + ROOK_TOWER_RADIUS * base_r)
    flare = _cylinder(flare_r, band.z_high, ROOK_TOWER_Z * height)
    return [flare, _cylinder(ROOK_TOWER_RADIUS * base_r, ROOK_TOWER_Z * height, height)]


def _knight_upper(height: float, width: float, band: GripBand) -> list[CollisionPrimitive]:
    base_r = width / 2
    plinth = _cylinder(KNIGHT_PLINTH_RADIUS * base_r, band.z_high, KNIGHT_PLINTH_TOP_Z * height)
    outline = knight_silhouette(height, width)
    y_min, z_min = (float(v) for v in outline.min(axis=0))
    y_max, z_max = (float(v) for v in outline.max(axis=0))
    # The box covers the head's core: the middle of the silhouette's extent, the core's thickness.
    y_lo, y_hi = y_min + 0.15 * (y_max - y_min), y_max - 0.15 * (y_max - y_min)
    z_lo, z_hi = KNIGHT_PLINTH_TOP_Z * height, z_max - 0.05 * (z_max - z_min)
    head = CollisionPrimitive(
        "box",
        (KNIGHT_HEAD_THICKNESS * width / 2, (y_hi - y_lo) / 2, (z_hi - z_lo) / 2),
        (0.0, (y_hi + y_lo) / 2, (z_hi + z_lo) / 2),
    )
    return [plinth, head]


def _bishop_upper(height: float, width: float, band: GripBand) -> list[CollisionPrimitive]:
    base_r = width / 2
    mitre_r = BISHOP_MITRE_RADIUS * base_r
    neck = _cylinder(BISHOP_NECK_RADIUS * base_r, band.z_high, BISHOP_MITRE_BOTTOM_Z * height)
    # A capsule through the mitre, from its bottom to its tip, and the ball on top.
    cap_r = 0.85 * mitre_r
    z_lo = BISHOP_MITRE_BOTTOM_Z * height
    z_hi = BISHOP_MITRE_TIP_Z * height
    half = max((z_hi - z_lo) / 2 - cap_r, 0.0)
    mitre = CollisionPrimitive("capsule", (cap_r, half, 0.0), (0.0, 0.0, (z_lo + z_hi) / 2))
    ball_r = BISHOP_BALL_RADIUS * height
    ball = CollisionPrimitive("sphere", (ball_r, 0.0, 0.0), (0.0, 0.0, height - ball_r))
    return [neck, mitre, ball]


def _queen_upper(height: float, width: float, band: GripBand) -> list[CollisionPrimitive]:
    base_r = width / 2
    crown_z = QUEEN_CROWN_Z * height
    body_r = 0.5 * (QUEEN_NECK_RADIUS + QUEEN_CROWN_RADIUS) * base_r
    crown_top = height - QUEEN_BALL_RADIUS * height
    crown = _cylinder(QUEEN_CROWN_RADIUS * base_r, crown_z, crown_top)
    return [_cylinder(body_r, band.z_high, crown_z), crown]


def _king_upper(height: float, width: float, band: GripBand) -> list[CollisionPrimitive]:
    base_r = width / 2
    rim_top = KING_RIM_TOP_Z * height
    body_r = 0.5 * (KING_NECK_RADIUS + KING_CROWN_RADIUS) * base_r
    half = (
        KING_CROSS_ARM_HALF_SPAN * width,
        KING_CROSS_HALF_THICKNESS * width,
        (height - rim_top) / 2,
    )
    cross = CollisionPrimitive("box", half, (0.0, 0.0, (height + rim_top) / 2))
    return [_cylinder(body_r, band.z_high, rim_top), cross]


_UPPER_COLLISION = {
    chess.PAWN: _pawn_upper,
    chess.KNIGHT: _knight_upper,
    chess.BISHOP: _bishop_upper,
    chess.ROOK: _rook_upper,
    chess.QUEEN: _queen_upper,
    chess.KING: _king_upper,
}
