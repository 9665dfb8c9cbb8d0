"""The turned pieces' meshes: pawn, rook, bishop, queen and king.

Each is an (r, z) profile revolved about z (:mod:`twin.assets.piece_profiles`) with the features
that tell them apart: the pawn's ball and collar, the rook's battlements (notches cut with a
boolean difference), the bishop's mitre with its diagonal slit and a small ball, the queen's
coronet of balls, the king's cross. Every builder takes the piece's SPEC height and base width
and returns its mesh in the piece frame.
"""

from __future__ import annotations

import math

import chess
import numpy as np
import trimesh

from twin.assets.piece_profiles import (
    ARC_POINTS,
    CORONET_BALL_SUBDIVISIONS,
    arc,
    ball_top,
    box_between,
    difference,
    half_round,
    quarter,
    revolve,
    stem,
    union,
)
from twin.core.piece_shapes import (
    BISHOP_BALL_RADIUS,
    BISHOP_COLLAR_RADIUS,
    BISHOP_COLLAR_THICKNESS,
    BISHOP_FINIAL_NECK_RADIUS,
    BISHOP_MITRE_BOTTOM_Z,
    BISHOP_MITRE_RADIUS,
    BISHOP_MITRE_TIP_RADIUS,
    BISHOP_MITRE_TIP_Z,
    BISHOP_MITRE_WIDEST_Z,
    BISHOP_NECK_RADIUS,
    BISHOP_SLIT_ANGLE_DEG,
    BISHOP_SLIT_BACK,
    BISHOP_SLIT_LENGTH,
    BISHOP_SLIT_WIDTH,
    BISHOP_SLIT_Z,
    BISHOP_WAIST_RADIUS,
    BISHOP_WAIST_Z,
    KING_COLLAR_RADIUS,
    KING_COLLAR_THICKNESS,
    KING_CROSS_ARM_BOTTOM_Z,
    KING_CROSS_ARM_HALF_SPAN,
    KING_CROSS_ARM_THICKNESS_RATIO,
    KING_CROSS_ARM_TOP_Z,
    KING_CROSS_BAR_HALF_WIDTH,
    KING_CROSS_BOTTOM_Z,
    KING_CROSS_HALF_THICKNESS,
    KING_CROWN_RADIUS,
    KING_CROWN_Z,
    KING_DOME_RADIUS,
    KING_DOME_TOP_Z,
    KING_FINIAL_RADIUS,
    KING_FINIAL_TOP_Z,
    KING_NECK_RADIUS,
    KING_NECK_Z,
    KING_RIM_TOP_Z,
    KING_WAIST_RADIUS,
    KING_WAIST_Z,
    PAWN_BALL_JOIN_RADIUS,
    PAWN_BALL_RADIUS,
    PAWN_COLLAR_RADIUS,
    PAWN_COLLAR_THICKNESS,
    PAWN_NECK_RADIUS,
    PAWN_NECK_Z,
    PAWN_WAIST_RADIUS,
    PAWN_WAIST_Z,
    QUEEN_BALL_RADIUS,
    QUEEN_COLLAR_RADIUS,
    QUEEN_COLLAR_THICKNESS,
    QUEEN_CORONET_BALL_RADIUS,
    QUEEN_CORONET_COUNT,
    QUEEN_CORONET_RING_RADIUS,
    QUEEN_CROWN_RADIUS,
    QUEEN_CROWN_Z,
    QUEEN_DOME_RADIUS,
    QUEEN_DOME_TOP_Z,
    QUEEN_FINIAL_NECK_RADIUS,
    QUEEN_NECK_RADIUS,
    QUEEN_NECK_Z,
    QUEEN_RIM_TOP_Z,
    QUEEN_WAIST_RADIUS,
    QUEEN_WAIST_Z,
    ROOK_CUP_DEPTH,
    ROOK_CUP_RADIUS,
    ROOK_NOTCH_COUNT,
    ROOK_NOTCH_DEPTH,
    ROOK_NOTCH_WIDTH,
    ROOK_RING_RADIUS,
    ROOK_TOWER_RADIUS,
    ROOK_TOWER_Z,
)


def build_pawn(height: float, width: float) -> trimesh.Trimesh:
    """The pawn: tapering body, collar, neck and ball."""
    base_r = width / 2
    band, profile = stem(chess.PAWN, width)
    waist_z = PAWN_WAIST_Z * height
    collar_top = waist_z + PAWN_COLLAR_THICKNESS * height
    upper = np.vstack(
        (
            half_round(
                PAWN_WAIST_RADIUS * base_r, PAWN_COLLAR_RADIUS * base_r, waist_z, collar_top
            ),
            [[PAWN_NECK_RADIUS * base_r, PAWN_NECK_Z * height]],
            ball_top(PAWN_BALL_RADIUS * base_r, height, PAWN_BALL_JOIN_RADIUS * base_r),
        )
    )
    return revolve(np.vstack((profile, upper)))


def build_rook(height: float, width: float) -> trimesh.Trimesh:
    """The rook: a flare to the tower, a ring at its foot, a hollow top with battlements."""
    base_r = width / 2
    band, profile = stem(chess.ROOK, width)
    tower_r = ROOK_TOWER_RADIUS * base_r
    tower_z = ROOK_TOWER_Z * height
    ring = ROOK_RING_RADIUS * base_r
    cup_r = ROOK_CUP_RADIUS * base_r
    cup_z = height - ROOK_CUP_DEPTH * height
    upper = np.vstack(
        (
            quarter((band.radius, band.z_high), (tower_r, tower_z), "v"),
            arc(tower_r, tower_z + ring, ring, ring, -math.pi / 2, math.pi / 2, ARC_POINTS),
            [[tower_r, height], [cup_r, height], [cup_r, cup_z], [0.0, cup_z]],
        )
    )
    body = revolve(np.vstack((profile, upper)))
    return difference(body, _rook_notches(height, width, cup_r, tower_r))


def _rook_notches(
    height: float, width: float, cup_r: float, tower_r: float
) -> list[trimesh.Trimesh]:
    """Boxes that cut the battlements' notches through the tower wall."""
    half_w = ROOK_NOTCH_WIDTH * width / 2
    depth = ROOK_NOTCH_DEPTH * height
    margin = 0.2 * (tower_r - cup_r)
    notches = []
    for k in range(ROOK_NOTCH_COUNT):
        angle = (k + 0.5) * 2 * math.pi / ROOK_NOTCH_COUNT
        box = box_between(
            (cup_r - margin, -half_w, height - depth), (tower_r + margin, half_w, height + depth)
        )
        box.apply_transform(trimesh.transformations.rotation_matrix(angle, (0, 0, 1)))
        notches.append(box)
    return notches


def build_bishop(height: float, width: float) -> trimesh.Trimesh:
    """The bishop: tapering body, collar, neck, the slit mitre and a small ball."""
    base_r = width / 2
    band, profile = stem(chess.BISHOP, width)
    waist_z = BISHOP_WAIST_Z * height
    collar_top = waist_z + BISHOP_COLLAR_THICKNESS * height
    neck_r = BISHOP_NECK_RADIUS * base_r
    ball_r = BISHOP_BALL_RADIUS * height
    upper = np.vstack(
        (
            half_round(
                BISHOP_WAIST_RADIUS * base_r, BISHOP_COLLAR_RADIUS * base_r, waist_z, collar_top
            ),
            _mitre(height, width, neck_r),
            ball_top(ball_r, height, BISHOP_FINIAL_NECK_RADIUS * base_r),
        )
    )
    body = revolve(np.vstack((profile, upper)))
    return difference(body, [_bishop_slit(height, width)])


def _mitre(height: float, width: float, neck_r: float) -> np.ndarray:
    """The bishop's mitre: a half ellipse from the neck to its widest, then an ogive to the tip."""
    base_r = width / 2
    mitre_r = BISHOP_MITRE_RADIUS * base_r
    widest_z = BISHOP_MITRE_WIDEST_Z * height
    bottom_z = BISHOP_MITRE_BOTTOM_Z * height
    t0 = -math.acos(neck_r / mitre_r)
    lower_az = (widest_z - bottom_z) / -math.sin(t0)
    lower = arc(0.0, widest_z, mitre_r, lower_az, t0, 0.0, 2 * ARC_POINTS)
    tip_r = BISHOP_MITRE_TIP_RADIUS * base_r
    s = np.linspace(0.0, 1.0, 2 * ARC_POINTS)[1:]
    upper = np.column_stack(
        (
            tip_r + (mitre_r - tip_r) * np.cos(s * math.pi / 2),
            widest_z + s * (BISHOP_MITRE_TIP_Z * height - widest_z),
        )
    )
    return np.vstack((lower, upper))


def _bishop_slit(height: float, width: float) -> trimesh.Trimesh:
    """A thin slab, tilted in the x-z plane, cutting the front (+y) of the mitre."""
    half_t = BISHOP_SLIT_WIDTH * width / 2
    half_l = BISHOP_SLIT_LENGTH * width / 2
    slab = box_between((-half_t, -BISHOP_SLIT_BACK * width, -half_l), (half_t, width, half_l))
    tilt = math.radians(BISHOP_SLIT_ANGLE_DEG)
    slab.apply_transform(trimesh.transformations.rotation_matrix(tilt, (0, 1, 0)))
    slab.apply_translation((0.0, 0.0, BISHOP_SLIT_Z * height))
    return slab


def _crowned_profile(
    piece_type: int,
    height: float,
    width: float,
    shape: dict[str, float],
) -> np.ndarray:
    """Profile of the queen / king from the axis at z = 0 to the top of the dome."""
    base_r = width / 2
    _, profile = stem(piece_type, width)
    waist_z = shape["waist_z"] * height
    collar_top = waist_z + shape["collar_thickness"] * height
    neck = (shape["neck_radius"] * base_r, shape["neck_z"] * height)
    crown = (shape["crown_radius"] * base_r, shape["crown_z"] * height)
    rim_top = shape["rim_top_z"] * height
    dome = (shape["dome_radius"] * base_r, rim_top)
    dome_top = (shape["dome_top_radius"] * base_r, shape["dome_top_z"] * height)
    upper = np.vstack(
        (
            half_round(
                shape["waist_radius"] * base_r, shape["collar_radius"] * base_r, waist_z, collar_top
            ),
            [[neck[0], collar_top]],
            quarter(neck, crown, "v"),
            [[crown[0], rim_top]],
            quarter(dome, dome_top, "v"),
        )
    )
    return np.vstack((profile, upper))


def build_queen(height: float, width: float) -> trimesh.Trimesh:
    """The queen: the crowned profile with a ball on top, and the coronet of balls."""
    base_r = width / 2
    shape = {
        "waist_radius": QUEEN_WAIST_RADIUS,
        "waist_z": QUEEN_WAIST_Z,
        "collar_radius": QUEEN_COLLAR_RADIUS,
        "collar_thickness": QUEEN_COLLAR_THICKNESS,
        "neck_radius": QUEEN_NECK_RADIUS,
        "neck_z": QUEEN_NECK_Z,
        "crown_radius": QUEEN_CROWN_RADIUS,
        "crown_z": QUEEN_CROWN_Z,
        "rim_top_z": QUEEN_RIM_TOP_Z,
        "dome_radius": QUEEN_DOME_RADIUS,
        "dome_top_radius": QUEEN_FINIAL_NECK_RADIUS,
        "dome_top_z": QUEEN_DOME_TOP_Z,
    }
    profile = np.vstack(
        (
            _crowned_profile(chess.QUEEN, height, width, shape),
            ball_top(QUEEN_BALL_RADIUS * height, height, QUEEN_FINIAL_NECK_RADIUS * base_r),
        )
    )
    return union([revolve(profile), *_coronet(height, width)])


def _coronet(height: float, width: float) -> list[trimesh.Trimesh]:
    """The queen's ring of balls on the crown rim."""
    base_r = width / 2
    ball_r = QUEEN_CORONET_BALL_RADIUS * base_r
    ring_r = QUEEN_CORONET_RING_RADIUS * base_r
    z = QUEEN_RIM_TOP_Z * height + 0.5 * ball_r
    balls = []
    for k in range(QUEEN_CORONET_COUNT):
        angle = k * 2 * math.pi / QUEEN_CORONET_COUNT
        ball = trimesh.creation.icosphere(subdivisions=CORONET_BALL_SUBDIVISIONS, radius=ball_r)
        ball.apply_translation((ring_r * math.cos(angle), ring_r * math.sin(angle), z))
        balls.append(ball)
    return balls


def build_king(height: float, width: float) -> trimesh.Trimesh:
    """The king: the crowned profile with a finial, and the cross."""
    base_r = width / 2
    shape = {
        "waist_radius": KING_WAIST_RADIUS,
        "waist_z": KING_WAIST_Z,
        "collar_radius": KING_COLLAR_RADIUS,
        "collar_thickness": KING_COLLAR_THICKNESS,
        "neck_radius": KING_NECK_RADIUS,
        "neck_z": KING_NECK_Z,
        "crown_radius": KING_CROWN_RADIUS,
        "crown_z": KING_CROWN_Z,
        "rim_top_z": KING_RIM_TOP_Z,
        "dome_radius": KING_DOME_RADIUS,
        "dome_top_radius": KING_FINIAL_RADIUS,
        "dome_top_z": KING_DOME_TOP_Z,
    }
    finial_r = KING_FINIAL_RADIUS * base_r
    profile = np.vstack(
        (
            _crowned_profile(chess.KING, height, width, shape),
            [[finial_r, KING_FINIAL_TOP_Z * height], [0.0, KING_FINIAL_TOP_Z * height]],
        )
    )
    return union([revolve(profile), *_cross(height, width)])


def _cross(height: float, width: float) -> list[trimesh.Trimesh]:
    """The king's cross, in the x-z plane: an upright and the arms."""
    bar_x = KING_CROSS_BAR_HALF_WIDTH * width
    bar_y = KING_CROSS_HALF_THICKNESS * width
    arm_x = KING_CROSS_ARM_HALF_SPAN * width
    arm_y = KING_CROSS_ARM_THICKNESS_RATIO * bar_y
    upright = box_between((-bar_x, -bar_y, KING_CROSS_BOTTOM_Z * height), (bar_x, bar_y, height))
    arms = box_between(
        (-arm_x, -arm_y, KING_CROSS_ARM_BOTTOM_Z * height),
        (arm_x, arm_y, KING_CROSS_ARM_TOP_Z * height),
    )
    return [upright, arms]


