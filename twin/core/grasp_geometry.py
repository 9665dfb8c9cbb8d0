"""Where the fingers hold each piece, how far they stay open on it, and the gripper's footprint.

Pure geometry of the printed fingers (:mod:`twin.core.gripper_shape`) and the pieces' collision
primitives (:func:`twin.core.piece_collision.piece_collision`); no MuJoCo model.

* **Grasp height** (:func:`grasp_height`): the TCP, at the centre of the notched pad, at the
  middle of the piece's grip band, raised where the pad's lower edge would otherwise reach the
  piece's base disk (see :mod:`twin.core.motion_config`). For the pawn, bishop, queen and king
  the pad then touches only the stem; for the knight and the rook, whose band is lower than the
  pad is tall, its upper part also touches the wider primitive above the band.
* **Grip radius** (:func:`grip_radius`): the largest radial extent of the piece over the pad's
  height (a box counts with its half-diagonal plus its offset, an upper bound for any yaw).
* **Opening** (:func:`finger_opening`): a finger's joint position when the V notch closes on a
  cylinder of that radius. The notch's faces meet at :data:`twin.config.FINGER_NOTCH_ANGLE_DEG`,
  so a cylinder of radius r touches both faces when the apex is ``r / sin(angle / 2)`` from its
  axis; the finger's inner face (its joint position) is the notch depth closer.
* **Footprints**: seen from above, each finger is a ``depth x width`` rectangle from its inner
  face outwards. Open, the inner faces are ``GRIPPER_OPEN_WIDTH / 2`` from the hand axis; closed
  on a piece, at its opening. :func:`closed_footprint_radius` is the rectangle's far corner
  distance, the swept half-width of a slide in the worst direction relative to the fixed yaw.
"""

from __future__ import annotations

import functools
import math

import chess
import numpy as np

from twin import config
from twin.core import gripper_shape, motion_config, piece_shapes
from twin.core.piece_collision import CollisionPrimitive, piece_collision


def base_disk_top(piece_type: chess.PieceType) -> float:
    """Return the height of the top of a piece's base disk (its lowest collision primitive), m."""
    prim = piece_collision(piece_type)[0]
    return prim.pos[2] + prim.size[1]


@functools.lru_cache(maxsize=None)
def grasp_height(piece_type: chess.PieceType) -> float:
    """Return the TCP's height above the surface a piece stands on when the fingers grip it, m.

    The pad's centre at the middle of the grip band, or higher where its lower edge would come
    within :data:`~twin.core.motion_config.BASE_DISK_CLEARANCE` of the base disk.
    """
    band = piece_shapes.grip_band(piece_type)
    lowest = (base_disk_top(piece_type) + motion_config.BASE_DISK_CLEARANCE
              + motion_config.PAD_HALF_HEIGHT)
    return max(band.z_mid, lowest)


def approach_height(piece_type: chess.PieceType) -> float:
    """Return the TCP's approach / hop / carry height above the piece's surface, m."""
    return grasp_height(piece_type) + motion_config.APPROACH_CLEARANCE


def slide_height(piece_type: chess.PieceType) -> float:
    """Return the TCP's slide height above the surface (the piece carried just clear of it), m."""
    return grasp_height(piece_type) + motion_config.SLIDE_LIFT


def release_height(piece_type: chess.PieceType) -> float:
    """Return the TCP's height above the surface where the fingers let a piece go, m."""
    return grasp_height(piece_type) + motion_config.RELEASE_LIFT


def pad_span(piece_type: chess.PieceType) -> tuple[float, float]:
    """Return the (bottom, top) heights of the pad above the surface at the grasp height, m."""
    centre = grasp_height(piece_type)
    return centre - motion_config.PAD_HALF_HEIGHT, centre + motion_config.PAD_HALF_HEIGHT


def _radial_extent(prim: CollisionPrimitive, z_low: float, z_high: float) -> float:
    """Return a primitive's largest distance from the piece axis within a height range (0: none)."""
    lo, hi = prim.aabb()
    if hi[2] <= z_low or lo[2] >= z_high:
        return 0.0
    offset = math.hypot(prim.pos[0], prim.pos[1])
    if prim.kind == "box":
        return offset + math.hypot(prim.size[0], prim.size[1])
    if prim.kind == "sphere":
        dz = max(0.0, z_low - prim.pos[2], prim.pos[2] - z_high)
        return offset + math.sqrt(max(prim.size[0] ** 2 - dz ** 2, 0.0))
    return offset + prim.size[0]  # cylinder, capsule


@functools.lru_cache(maxsize=None)
def grip_radius(piece_type: chess.PieceType) -> float:
    """Return the largest radial extent of a piece over the pad's height at the grasp, m."""
    z_low, z_high = pad_span(piece_type)
    return max(_radial_extent(p, z_low, z_high) for p in piece_collision(piece_type)[1:])


def finger_opening(radius: float) -> float:
    """Return the finger joint position (m) at which the V notch closes on a cylinder of a radius."""
    half_angle = math.radians(config.FINGER_NOTCH_ANGLE_DEG) / 2
    return max(radius / math.sin(half_angle) - gripper_shape.notch_depth(), 0.0)


def stem_opening(piece_type: chess.PieceType) -> float:
    """Return the finger joint position (m) on a piece's grip band (the narrowest grip)."""
    return finger_opening(piece_shapes.grip_band(piece_type).radius)


def expected_opening(piece_type: chess.PieceType) -> float:
    """Return the finger joint position (m) at which the fingers stop on a piece."""
    return finger_opening(grip_radius(piece_type))


def closed_footprint_radius(piece_type: chess.PieceType) -> float:
    """Return the far-corner distance of the fingers closed on a piece from its axis, m."""
    _, _, depth = config.FINGER_SIZE
    return math.hypot(expected_opening(piece_type) + depth, config.FINGER_SIZE[0] / 2)


def slide_clearance() -> float:
    """Return the sweep radius of a slide: the largest closed footprint over the piece types, m.

    During a slide the fingers are closed on the piece at the fixed hand yaw, so in the worst
    direction of motion they reach :func:`closed_footprint_radius` from the piece's axis across
    the path; the largest over the piece types is the knight's (its grip radius counts the
    head's box with its half-diagonal).
    """
    return max(closed_footprint_radius(pt) for pt in chess.PIECE_TYPES)


def open_finger_clearance(neighbour_offset: np.ndarray, neighbour_radius: float,
                          yaw: float = motion_config.HAND_YAW) -> float:
    """Return the gap between the open fingers and a neighbouring disk (negative: overlap), m.

    Args:
        neighbour_offset: (x, y) of the neighbour's axis from the grasped piece's axis.
        neighbour_radius: Its radius.
        yaw: Direction along which the fingers close.
    """
    width, _, depth = config.FINGER_SIZE
    c, s = math.cos(yaw), math.sin(yaw)
    along = abs(c * neighbour_offset[0] + s * neighbour_offset[1])
    across = abs(-s * neighbour_offset[0] + c * neighbour_offset[1])
    inner = config.GRIPPER_OPEN_WIDTH / 2
    dx = max(inner - along, 0.0, along - (inner + depth))
    dy = max(across - width / 2, 0.0)
    return math.hypot(dx, dy) - neighbour_radius
