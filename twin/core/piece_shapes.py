"""The Staunton No. 4 pieces' shape: proportions, names and the grip band, as pure numbers.

The design of every piece, shared by its mesh (:mod:`twin.assets.pieces`) and its collision
primitives (:mod:`twin.core.piece_collision`). Every piece lives in its own frame: metres, the flat
base standing on z = 0, the axis along +z, centred at x = y = 0, and "front" along +y (the knight's
nose and the bishop's slit face +y; the king's cross lies in the x-z plane). Heights and base
widths come from :data:`twin.config.PIECE_DIMENSIONS` (SPEC); every other number below is a
fraction of them.

Every piece has a flat base disk of the full base width and, just above it, a cylindrical stem where
the fingers grip (:func:`grip_band`); it is narrower than the open gripper with clearance, and on
the queen and king (whose base is wider than the open gripper) it starts above the base flange.

Radial numbers are fractions of the base radius ``R = width / 2``; heights of the base features
(which scale with the base) are fractions of the base width ``W``; heights of the upper features are
fractions of the piece height ``H``.
"""

from __future__ import annotations

from dataclasses import dataclass

import chess
import numpy as np

from twin.config import GRIPPER_OPEN_WIDTH, PIECE_DIMENSIONS

# --------------------------------------------------------------------------------------------
# Common base (every piece): base disk, a bead on it, a cove up to the grip stem.
# --------------------------------------------------------------------------------------------
BASE_DISK_HEIGHT = 0.12  # of W: the flat bottom disk of the full base width
BASE_BEVEL = 0.03  # of W: rounded top edge of the disk
BASE_BEAD_OUTER = 0.86  # of R: outer radius of the bead on the disk
BASE_BEAD_RADIUS = 0.06  # of W: radius of that bead
BASE_COVE_HEIGHT = 0.08  # of W: the concave cove from the bead up to the grip stem

# --------------------------------------------------------------------------------------------
# Grip stem of each piece: radius (of R) and top of the cylindrical band (of H).
# --------------------------------------------------------------------------------------------
STEM_RADIUS: dict[int, float] = {
    chess.PAWN: 0.65,
    chess.ROOK: 0.60,
    chess.KNIGHT: 0.57,
    chess.BISHOP: 0.55,
    chess.QUEEN: 0.47,
    chess.KING: 0.45,
}
STEM_TOP: dict[int, float] = {
    chess.PAWN: 0.38,
    chess.ROOK: 0.50,
    chess.KNIGHT: 0.30,
    chess.BISHOP: 0.30,
    chess.QUEEN: 0.30,
    chess.KING: 0.28,
}

# --------------------------------------------------------------------------------------------
# Pawn: tapering body, collar, neck, ball.
# --------------------------------------------------------------------------------------------
PAWN_WAIST_RADIUS = 0.50  # of R, under the collar
PAWN_WAIST_Z = 0.55  # of H
PAWN_COLLAR_RADIUS = 0.78  # of R
PAWN_COLLAR_THICKNESS = 0.06  # of H
PAWN_NECK_RADIUS = 0.36  # of R
PAWN_NECK_Z = 0.66  # of H, top of the neck's narrowest point
PAWN_BALL_RADIUS = 0.64  # of R
PAWN_BALL_JOIN_RADIUS = 0.38  # of R, where the ball meets the neck

# --------------------------------------------------------------------------------------------
# Rook: flare to a tower, a ring at its foot, a hollow top with battlements.
# --------------------------------------------------------------------------------------------
ROOK_TOWER_RADIUS = 0.80  # of R
ROOK_TOWER_Z = 0.60  # of H, where the flare from the stem meets the tower
ROOK_RING_RADIUS = 0.05  # of R, half-round ring at the foot of the tower
ROOK_CUP_RADIUS = 0.60  # of R, inner radius of the hollow top
ROOK_CUP_DEPTH = 0.15  # of H
ROOK_NOTCH_COUNT = 6  # battlements: notches through the wall
ROOK_NOTCH_WIDTH = 0.12  # of W
ROOK_NOTCH_DEPTH = 0.10  # of H (less than the cup depth, so each notch goes through the wall)

# --------------------------------------------------------------------------------------------
# Bishop: tapering body, collar, neck, egg-shaped mitre with a diagonal slit, small ball.
# --------------------------------------------------------------------------------------------
BISHOP_WAIST_RADIUS = 0.33  # of R
BISHOP_WAIST_Z = 0.42  # of H
BISHOP_COLLAR_RADIUS = 0.68  # of R
BISHOP_COLLAR_THICKNESS = 0.045  # of H
BISHOP_NECK_RADIUS = 0.30  # of R
BISHOP_MITRE_BOTTOM_Z = 0.48  # of H
BISHOP_MITRE_RADIUS = 0.62  # of R, widest
BISHOP_MITRE_WIDEST_Z = 0.64  # of H
BISHOP_MITRE_TIP_RADIUS = 0.12  # of R
BISHOP_MITRE_TIP_Z = 0.89  # of H
BISHOP_BALL_RADIUS = 0.045  # of H
BISHOP_FINIAL_NECK_RADIUS = 0.10  # of R
BISHOP_SLIT_WIDTH = 0.07  # of W
BISHOP_SLIT_LENGTH = 0.70  # of W
BISHOP_SLIT_Z = 0.72  # of H, centre of the slit on the axis
BISHOP_SLIT_BACK = 0.10  # of W: the slit goes this far past the axis (the back stays whole)
BISHOP_SLIT_ANGLE_DEG = 45.0  # tilt of the slit from vertical

# --------------------------------------------------------------------------------------------
# Queen: tapering body, collar, flared body, crown rim, coronet of balls, dome, ball on top.
# --------------------------------------------------------------------------------------------
QUEEN_WAIST_RADIUS = 0.36  # of R
QUEEN_WAIST_Z = 0.44  # of H
QUEEN_COLLAR_RADIUS = 0.60  # of R
QUEEN_COLLAR_THICKNESS = 0.045  # of H
QUEEN_NECK_RADIUS = 0.28  # of R
QUEEN_NECK_Z = 0.50  # of H
QUEEN_CROWN_RADIUS = 0.58  # of R
QUEEN_CROWN_Z = 0.78  # of H, where the flare reaches the crown rim
QUEEN_RIM_TOP_Z = 0.81  # of H
QUEEN_DOME_RADIUS = 0.46  # of R, where the dome starts inside the rim
QUEEN_DOME_TOP_Z = 0.90  # of H
QUEEN_FINIAL_NECK_RADIUS = 0.10  # of R
QUEEN_BALL_RADIUS = 0.04  # of H
QUEEN_CORONET_COUNT = 8
QUEEN_CORONET_BALL_RADIUS = 0.10  # of R
QUEEN_CORONET_RING_RADIUS = 0.52  # of R

# --------------------------------------------------------------------------------------------
# King: tapering body, collar, flared body, crown rim, dome, finial, cross (in the x-z plane).
# --------------------------------------------------------------------------------------------
KING_WAIST_RADIUS = 0.30  # of R
KING_WAIST_Z = 0.42  # of H
KING_COLLAR_RADIUS = 0.62  # of R
KING_COLLAR_THICKNESS = 0.04  # of H
KING_NECK_RADIUS = 0.27  # of R
KING_NECK_Z = 0.47  # of H
KING_CROWN_RADIUS = 0.56  # of R
KING_CROWN_Z = 0.76  # of H
KING_RIM_TOP_Z = 0.79  # of H
KING_DOME_RADIUS = 0.45  # of R
KING_DOME_TOP_Z = 0.855  # of H
KING_FINIAL_RADIUS = 0.14  # of R
KING_FINIAL_TOP_Z = 0.87  # of H
KING_CROSS_BOTTOM_Z = 0.865  # of H (inside the finial)
KING_CROSS_BAR_HALF_WIDTH = 0.05  # of W: half-width (x) of the upright
KING_CROSS_HALF_THICKNESS = 0.04  # of W: half-thickness (y) of the upright
KING_CROSS_ARM_HALF_SPAN = 0.17  # of W: half-span (x) of the arms
KING_CROSS_ARM_BOTTOM_Z = 0.915  # of H
KING_CROSS_ARM_TOP_Z = 0.96  # of H
KING_CROSS_ARM_THICKNESS_RATIO = 0.9  # arm thickness (y) relative to the upright's

# --------------------------------------------------------------------------------------------
# Knight: a turned base with a plinth, and the horse head (nose towards +y).
# --------------------------------------------------------------------------------------------
KNIGHT_PLINTH_RADIUS = 0.72  # of R
KNIGHT_PLINTH_Z = 0.35  # of H, where the flare from the stem meets the plinth
KNIGHT_PLINTH_TOP_Z = 0.40  # of H
KNIGHT_PLINTH_ROUND = 0.07  # of R, rounded top edge of the plinth
KNIGHT_HEAD_BOTTOM_Z = 0.39  # of H (sunk into the plinth so the union overlaps)
#: Side silhouette of the head and neck, (y of W, z of H), counter-clockwise, nose at +y. Its top
#: (the ears) is rescaled to the piece height after smoothing.
KNIGHT_SILHOUETTE: tuple[tuple[float, float], ...] = (
    (-0.27, 0.39),  # back of the neck, bottom
    (0.21, 0.39),  # chest, bottom
    (0.25, 0.47),  # chest
    (0.19, 0.55),  # throat
    (0.23, 0.62),  # under the jaw
    (0.39, 0.64),  # chin
    (0.47, 0.68),  # muzzle
    (0.48, 0.75),  # nose
    (0.37, 0.83),  # bridge of the nose
    (0.21, 0.92),  # forehead
    (0.11, 0.97),  # front of the ear
    (0.04, 1.00),  # ear tip
    (-0.04, 0.93),  # back of the ear
    (-0.13, 0.90),  # poll
    (-0.26, 0.80),  # mane
    (-0.32, 0.63),  # back of the neck
    (-0.33, 0.48),
)
#: Corner-cutting (Chaikin) iterations that smooth the knight's silhouette.
KNIGHT_SMOOTHING_ITERATIONS = 2
KNIGHT_HEAD_THICKNESS = 0.34  # of W, full thickness (x) of the outer silhouette
KNIGHT_BEVEL_INSET = 0.04  # of W, inset of the thicker core
KNIGHT_CORE_THICKNESS = 0.44  # of W, full thickness (x) of the core

#: Piece type -> name.
PIECE_NAMES: dict[int, str] = {
    chess.PAWN: "pawn",
    chess.KNIGHT: "knight",
    chess.BISHOP: "bishop",
    chess.ROOK: "rook",
    chess.QUEEN: "queen",
    chess.KING: "king",
}

#: Largest radius allowed for the grip stem: half the open gripper less 6 mm of clearance, over 2.
MAX_GRIP_RADIUS = (GRIPPER_OPEN_WIDTH - 0.006) / 2
#: Smallest grip stem radius (a 12 mm stem).
MIN_GRIP_RADIUS = 0.006


@dataclass(frozen=True)
class GripBand:
    """The cylindrical stem of a piece where the fingers grip.

    Attributes:
        z_low: Bottom of the band in metres above the base.
        z_high: Top of the band in metres above the base.
        radius: Radius of the stem over the band in metres.
    """

    z_low: float
    z_high: float
    radius: float

    @property
    def z_mid(self) -> float:
        """Height of the band's middle in metres."""
        return 0.5 * (self.z_low + self.z_high)


def check_piece_type(piece_type: int) -> None:
    """Raise ValueError unless a value is a python-chess piece type (``chess.PAWN`` .. ``KING``)."""
    if piece_type not in PIECE_DIMENSIONS:
        raise ValueError(f"not a python-chess piece type: {piece_type!r}")


def piece_name(piece_type: int) -> str:
    """Return the lower-case name of a python-chess piece type ('pawn', 'knight', ...)."""
    check_piece_type(piece_type)
    return PIECE_NAMES[piece_type]


def base_top(width: float) -> float:
    """Height of the top of the base bead."""
    return (BASE_DISK_HEIGHT + BASE_BEAD_RADIUS) * width


def grip_band(piece_type: int) -> GripBand:
    """Return the cylindrical band of the stem where the fingers grip.

    Args:
        piece_type: python-chess piece type.

    Returns:
        The band; the mesh's radius over it equals ``radius``.
    """
    check_piece_type(piece_type)
    height, width = PIECE_DIMENSIONS[piece_type]
    z_low = base_top(width) + BASE_COVE_HEIGHT * width
    return GripBand(
        z_low=z_low,
        z_high=STEM_TOP[piece_type] * height,
        radius=STEM_RADIUS[piece_type] * width / 2,
    )


def knight_silhouette(height: float, width: float) -> np.ndarray:
    """The knight's smoothed side silhouette, (n, 2) points (y, z), its top at the piece height."""
    points = np.array(KNIGHT_SILHOUETTE, dtype=float) * (width, height)
    for _ in range(KNIGHT_SMOOTHING_ITERATIONS):
        points = chaikin(points)
    bottom = KNIGHT_HEAD_BOTTOM_Z * height
    z = points[:, 1]
    points[:, 1] = bottom + (z - bottom) * (height - bottom) / (z.max() - bottom)
    return points


def chaikin(points: np.ndarray) -> np.ndarray:
    """One round of Chaikin corner cutting of a closed polygon."""
    nxt = np.roll(points, -1, axis=0)
    return np.column_stack((0.75 * points + 0.25 * nxt, 0.25 * points + 0.75 * nxt)).reshape(-1, 2)
