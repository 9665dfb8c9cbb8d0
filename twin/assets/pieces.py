"""Staunton No. 4 chess pieces, generated in code with trimesh.

Every piece is built in its own frame: metres, the flat base standing on z = 0, the axis along +z,
centred at x = y = 0, and "front" along +y (the knight's nose and the bishop's slit face +y; the
king's cross lies in the x-z plane). Heights and base widths come from
:data:`twin.config.PIECE_DIMENSIONS` (SPEC); every other number below is a fraction of them.

Five pieces are turned profiles (a 2D (r, z) outline revolved about z) with the features that tell
them apart: the pawn's ball and collar, the rook's battlements (notches cut with a boolean
difference), the bishop's mitre with its diagonal slit and a small ball, the queen's coronet and
ball, the king's cross. The knight is a horse head (the side silhouette extruded, with a stepped
bevel) on a turned base. Booleans use the ``manifold`` engine, so every mesh is watertight.

Every piece has a flat base disk of the full base width and, just above it, a cylindrical stem where
the fingers grip (:func:`grip_band`); it is narrower than the open gripper with clearance, and on
the queen and king (whose base is wider than the open gripper) it starts above the base flange.
:func:`piece_collision` gives MuJoCo-style primitives for physics and grasping.

Radial numbers are fractions of the base radius ``R = width / 2``; heights of the base features
(which scale with the base) are fractions of the base width ``W``; heights of the upper features are
fractions of the piece height ``H``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import chess
import numpy as np
import trimesh
from shapely.geometry import MultiPolygon, Polygon

from twin.config import GRIPPER_OPEN_WIDTH, PIECE_DIMENSIONS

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
#: Corner-cutting (Chaikin) iterations that smooth the knight's silhouette.
KNIGHT_SMOOTHING_ITERATIONS = 2
#: Boolean engine (gives watertight results).
BOOLEAN_ENGINE = "manifold"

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

#: Distance (m) within which measure_mesh counts a vertex as part of the footprint.
FOOTPRINT_BAND = 0.003


# ============================================================================================
# Public data types
# ============================================================================================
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


@dataclass(frozen=True)
class Material:
    """Visual material of a set of pieces (MuJoCo ``<material>`` attributes).

    Attributes:
        name: Material name.
        rgba: Colour and alpha, each in [0, 1].
        specular: MuJoCo specular in [0, 1].
        shininess: MuJoCo shininess in [0, 1].
        reflectance: MuJoCo reflectance in [0, 1].
    """

    name: str
    rgba: tuple[float, float, float, float]
    specular: float
    shininess: float
    reflectance: float


#: Colour -> material: light boxwood / ivory for White, ebonised rosewood for Black.
PIECE_MATERIALS: dict[bool, Material] = {
    chess.WHITE: Material("piece_ivory", (0.93, 0.87, 0.74, 1.0), 0.30, 0.40, 0.03),
    chess.BLACK: Material("piece_dark_wood", (0.22, 0.12, 0.07, 1.0), 0.35, 0.50, 0.03),
}


# ============================================================================================
# Public functions
# ============================================================================================
def piece_name(piece_type: int) -> str:
    """Return the lower-case name of a python-chess piece type ('pawn', 'knight', ...)."""
    _check(piece_type)
    return PIECE_NAMES[piece_type]


def piece_mesh(piece_type: int) -> trimesh.Trimesh:
    """Return the visual mesh of a piece (a copy; the cached original stays untouched).

    Args:
        piece_type: python-chess piece type (``chess.PAWN`` .. ``chess.KING``).

    Returns:
        A watertight mesh in metres, the base on z = 0, the axis along +z, front along +y.
    """
    _check(piece_type)
    return _cached_piece_mesh(piece_type).copy()


def grip_band(piece_type: int) -> GripBand:
    """Return the cylindrical band of the stem where the fingers grip.

    Args:
        piece_type: python-chess piece type.

    Returns:
        The band; the mesh's radius over it equals ``radius``.
    """
    _check(piece_type)
    height, width = PIECE_DIMENSIONS[piece_type]
    z_low = _base_top(width) + BASE_COVE_HEIGHT * width
    return GripBand(
        z_low=z_low,
        z_high=STEM_TOP[piece_type] * height,
        radius=STEM_RADIUS[piece_type] * width / 2,
    )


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
    _check(piece_type)
    height, width = PIECE_DIMENSIONS[piece_type]
    band = grip_band(piece_type)
    disk_half = BASE_DISK_HEIGHT * width / 2
    prims = [
        CollisionPrimitive("cylinder", (width / 2, disk_half, 0.0), (0.0, 0.0, disk_half)),
        _cylinder(band.radius, band.z_low, band.z_high),
    ]
    return prims + _UPPER_COLLISION[piece_type](height, width, band)


def measure_mesh(mesh: trimesh.Trimesh) -> tuple[float, float]:
    """Measure a piece mesh.

    Args:
        mesh: The mesh, standing on its base.

    Returns:
        (height, base_width): the z extent, and the largest x or y extent of the vertices within
        3 mm of the bottom.
    """
    vertices = np.asarray(mesh.vertices)
    z = vertices[:, 2]
    foot = vertices[z <= z.min() + FOOTPRINT_BAND, :2]
    return float(np.ptp(z)), float(np.ptp(foot, axis=0).max())


# ============================================================================================
# Building
# ============================================================================================
def _check(piece_type: int) -> None:
    if piece_type not in PIECE_DIMENSIONS:
        raise ValueError(f"not a python-chess piece type: {piece_type!r}")


@functools.lru_cache(maxsize=None)
def _cached_piece_mesh(piece_type: int) -> trimesh.Trimesh:
    return _build_piece_mesh(piece_type)


def _build_piece_mesh(piece_type: int) -> trimesh.Trimesh:
    """Build a piece's mesh from scratch (no cache)."""
    _check(piece_type)
    height, width = PIECE_DIMENSIONS[piece_type]
    mesh = _BUILDERS[piece_type](height, width)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


# -------------------------------------------------------------------------------- profiles
def _arc(cr: float, cz: float, ar: float, az: float, t0: float, t1: float, n: int) -> np.ndarray:
    """Points of an ellipse arc r = cr + ar cos t, z = cz + az sin t, t from t0 to t1 (radians)."""
    t = np.linspace(t0, t1, n)
    return np.column_stack((cr + ar * np.cos(t), cz + az * np.sin(t)))


def _quarter(p0: tuple[float, float], p1: tuple[float, float], start: str) -> np.ndarray:
    """Quarter ellipse from p0 to p1, tangent at p0 horizontal (``'h'``) or vertical (``'v'``)."""
    (r0, z0), (r1, z1) = p0, p1
    t = np.linspace(0.0, math.pi / 2, ARC_POINTS)
    if start == "h":
        return np.column_stack((r0 + (r1 - r0) * np.sin(t), z1 + (z0 - z1) * np.cos(t)))
    return np.column_stack((r1 + (r0 - r1) * np.cos(t), z0 + (z1 - z0) * np.sin(t)))


def _half_round(r_inner: float, r_outer: float, z_bottom: float, z_top: float) -> np.ndarray:
    """A collar: a ledge out from r_inner, a half-round edge reaching r_outer, back to r_inner."""
    half = (z_top - z_bottom) / 2
    edge = _arc(r_outer - half, z_bottom + half, half, half, -math.pi / 2, math.pi / 2, ARC_POINTS)
    return np.vstack(([[r_inner, z_bottom]], edge, [[r_inner, z_top]]))


def _ball_top(radius: float, z_top: float, r_join: float) -> np.ndarray:
    """A ball ending on the axis at z_top, from the point on it at radius r_join."""
    t0 = -math.acos(min(r_join / radius, 1.0))
    return _arc(0.0, z_top - radius, radius, radius, t0, math.pi / 2, BALL_POINTS)


def _base_top(width: float) -> float:
    """Height of the top of the base bead."""
    return (BASE_DISK_HEIGHT + BASE_BEAD_RADIUS) * width


def _base_profile(width: float, band: GripBand) -> np.ndarray:
    """Profile from the axis at z = 0 over the base disk and its bead, up the cove to the stem."""
    base_r = width / 2
    disk_h = BASE_DISK_HEIGHT * width
    bevel = BASE_BEVEL * width
    bead_r = BASE_BEAD_RADIUS * width
    bead_c = BASE_BEAD_OUTER * base_r - bead_r
    corner = _arc(base_r - bevel, disk_h - bevel, bevel, bevel, 0.0, math.pi / 2, ARC_POINTS)
    bead = _arc(bead_c, disk_h, bead_r, bead_r, 0.0, math.pi / 2, ARC_POINTS)
    cove = _quarter((bead_c, disk_h + bead_r), (band.radius, band.z_low), "h")
    return np.vstack(([[0.0, 0.0], [base_r, 0.0]], corner, [[bead_c + bead_r, disk_h]], bead, cove))


def _revolve(profile: np.ndarray) -> trimesh.Trimesh:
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


def _stem(piece_type: int, width: float) -> tuple[GripBand, np.ndarray]:
    """The band and the profile from the axis at z = 0 to the top of the grip stem."""
    band = grip_band(piece_type)
    profile = np.vstack((_base_profile(width, band), [[band.radius, band.z_high]]))
    return band, profile


# -------------------------------------------------------------------------------- booleans
def _union(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    return trimesh.boolean.union(meshes, engine=BOOLEAN_ENGINE)


def _difference(mesh: trimesh.Trimesh, cutters: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    return trimesh.boolean.difference([mesh, *cutters], engine=BOOLEAN_ENGINE)


def _box(lo: tuple[float, float, float], hi: tuple[float, float, float]) -> trimesh.Trimesh:
    """Axis-aligned box between two corners."""
    lo_a, hi_a = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return trimesh.creation.box(
        extents=hi_a - lo_a, transform=trimesh.transformations.translation_matrix((lo_a + hi_a) / 2)
    )


# -------------------------------------------------------------------------------- pieces
def _build_pawn(height: float, width: float) -> trimesh.Trimesh:
    base_r = width / 2
    band, profile = _stem(chess.PAWN, width)
    waist_z = PAWN_WAIST_Z * height
    collar_top = waist_z + PAWN_COLLAR_THICKNESS * height
    upper = np.vstack(
        (
            _half_round(
                PAWN_WAIST_RADIUS * base_r, PAWN_COLLAR_RADIUS * base_r, waist_z, collar_top
            ),
            [[PAWN_NECK_RADIUS * base_r, PAWN_NECK_Z * height]],
            _ball_top(PAWN_BALL_RADIUS * base_r, height, PAWN_BALL_JOIN_RADIUS * base_r),
        )
    )
    return _revolve(np.vstack((profile, upper)))


def _build_rook(height: float, width: float) -> trimesh.Trimesh:
    base_r = width / 2
    band, profile = _stem(chess.ROOK, width)
    tower_r = ROOK_TOWER_RADIUS * base_r
    tower_z = ROOK_TOWER_Z * height
    ring = ROOK_RING_RADIUS * base_r
    cup_r = ROOK_CUP_RADIUS * base_r
    cup_z = height - ROOK_CUP_DEPTH * height
    upper = np.vstack(
        (
            _quarter((band.radius, band.z_high), (tower_r, tower_z), "v"),
            _arc(tower_r, tower_z + ring, ring, ring, -math.pi / 2, math.pi / 2, ARC_POINTS),
            [[tower_r, height], [cup_r, height], [cup_r, cup_z], [0.0, cup_z]],
        )
    )
    body = _revolve(np.vstack((profile, upper)))
    return _difference(body, _rook_notches(height, width, cup_r, tower_r))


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
        box = _box(
            (cup_r - margin, -half_w, height - depth), (tower_r + margin, half_w, height + depth)
        )
        box.apply_transform(trimesh.transformations.rotation_matrix(angle, (0, 0, 1)))
        notches.append(box)
    return notches


def _build_bishop(height: float, width: float) -> trimesh.Trimesh:
    base_r = width / 2
    band, profile = _stem(chess.BISHOP, width)
    waist_z = BISHOP_WAIST_Z * height
    collar_top = waist_z + BISHOP_COLLAR_THICKNESS * height
    neck_r = BISHOP_NECK_RADIUS * base_r
    ball_r = BISHOP_BALL_RADIUS * height
    upper = np.vstack(
        (
            _half_round(
                BISHOP_WAIST_RADIUS * base_r, BISHOP_COLLAR_RADIUS * base_r, waist_z, collar_top
            ),
            _mitre(height, width, neck_r),
            _ball_top(ball_r, height, BISHOP_FINIAL_NECK_RADIUS * base_r),
        )
    )
    body = _revolve(np.vstack((profile, upper)))
    return _difference(body, [_bishop_slit(height, width)])


def _mitre(height: float, width: float, neck_r: float) -> np.ndarray:
    """The bishop's mitre: a half ellipse from the neck to its widest, then an ogive to the tip."""
    base_r = width / 2
    mitre_r = BISHOP_MITRE_RADIUS * base_r
    widest_z = BISHOP_MITRE_WIDEST_Z * height
    bottom_z = BISHOP_MITRE_BOTTOM_Z * height
    t0 = -math.acos(neck_r / mitre_r)
    lower_az = (widest_z - bottom_z) / -math.sin(t0)
    lower = _arc(0.0, widest_z, mitre_r, lower_az, t0, 0.0, 2 * ARC_POINTS)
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
    slab = _box((-half_t, -BISHOP_SLIT_BACK * width, -half_l), (half_t, width, half_l))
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
    _, profile = _stem(piece_type, width)
    waist_z = shape["waist_z"] * height
    collar_top = waist_z + shape["collar_thickness"] * height
    neck = (shape["neck_radius"] * base_r, shape["neck_z"] * height)
    crown = (shape["crown_radius"] * base_r, shape["crown_z"] * height)
    rim_top = shape["rim_top_z"] * height
    dome = (shape["dome_radius"] * base_r, rim_top)
    dome_top = (shape["dome_top_radius"] * base_r, shape["dome_top_z"] * height)
    upper = np.vstack(
        (
            _half_round(
                shape["waist_radius"] * base_r, shape["collar_radius"] * base_r, waist_z, collar_top
            ),
            [[neck[0], collar_top]],
            _quarter(neck, crown, "v"),
            [[crown[0], rim_top]],
            _quarter(dome, dome_top, "v"),
        )
    )
    return np.vstack((profile, upper))


def _build_queen(height: float, width: float) -> trimesh.Trimesh:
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
            _ball_top(QUEEN_BALL_RADIUS * height, height, QUEEN_FINIAL_NECK_RADIUS * base_r),
        )
    )
    return _union([_revolve(profile), *_coronet(height, width)])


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


def _build_king(height: float, width: float) -> trimesh.Trimesh:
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
    return _union([_revolve(profile), *_cross(height, width)])


def _cross(height: float, width: float) -> list[trimesh.Trimesh]:
    """The king's cross, in the x-z plane: an upright and the arms."""
    bar_x = KING_CROSS_BAR_HALF_WIDTH * width
    bar_y = KING_CROSS_HALF_THICKNESS * width
    arm_x = KING_CROSS_ARM_HALF_SPAN * width
    arm_y = KING_CROSS_ARM_THICKNESS_RATIO * bar_y
    upright = _box((-bar_x, -bar_y, KING_CROSS_BOTTOM_Z * height), (bar_x, bar_y, height))
    arms = _box(
        (-arm_x, -arm_y, KING_CROSS_ARM_BOTTOM_Z * height),
        (arm_x, arm_y, KING_CROSS_ARM_TOP_Z * height),
    )
    return [upright, arms]


def _build_knight(height: float, width: float) -> trimesh.Trimesh:
    base_r = width / 2
    band, profile = _stem(chess.KNIGHT, width)
    plinth = (KNIGHT_PLINTH_RADIUS * base_r, KNIGHT_PLINTH_Z * height)
    plinth_top = KNIGHT_PLINTH_TOP_Z * height
    rounding = KNIGHT_PLINTH_ROUND * base_r
    upper = np.vstack(
        (
            _quarter((band.radius, band.z_high), plinth, "v"),
            [[plinth[0], plinth_top - rounding]],
            _quarter((plinth[0], plinth_top - rounding), (plinth[0] - rounding, plinth_top), "v"),
            [[0.0, plinth_top]],
        )
    )
    base = _revolve(np.vstack((profile, upper)))
    return _union([base, *_knight_head(height, width)])


def _knight_silhouette(height: float, width: float) -> Polygon:
    """The smoothed side silhouette in (y, z), its top rescaled to the piece height."""
    points = np.array(KNIGHT_SILHOUETTE, dtype=float) * (width, height)
    for _ in range(KNIGHT_SMOOTHING_ITERATIONS):
        points = _chaikin(points)
    bottom = KNIGHT_HEAD_BOTTOM_Z * height
    z = points[:, 1]
    points[:, 1] = bottom + (z - bottom) * (height - bottom) / (z.max() - bottom)
    return Polygon(points)


def _chaikin(points: np.ndarray) -> np.ndarray:
    """One round of Chaikin corner cutting of a closed polygon."""
    nxt = np.roll(points, -1, axis=0)
    return np.column_stack((0.75 * points + 0.25 * nxt, 0.25 * points + 0.75 * nxt)).reshape(-1, 2)


def _extrude_side(outline: Polygon, thickness: float) -> trimesh.Trimesh:
    """Extrude a (y, z) outline symmetrically along x."""
    slab = trimesh.creation.extrude_polygon(outline, thickness)
    # extrude_polygon gives (u, v, w) = (y, z, x); map to (x, y, z) and centre in x.
    to_piece = np.array(
        [[0, 0, 1, -thickness / 2], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float
    )
    slab.apply_transform(to_piece)
    return slab


def _knight_head(height: float, width: float) -> list[trimesh.Trimesh]:
    """The horse head: the silhouette extruded, plus a thicker inset core (a stepped bevel)."""
    outline = _knight_silhouette(height, width)
    core = outline.buffer(-KNIGHT_BEVEL_INSET * width, join_style=2)
    if isinstance(core, MultiPolygon):
        core = max(core.geoms, key=lambda g: g.area)
    return [
        _extrude_side(outline, KNIGHT_HEAD_THICKNESS * width),
        _extrude_side(core, KNIGHT_CORE_THICKNESS * width),
    ]


_BUILDERS = {
    chess.PAWN: _build_pawn,
    chess.KNIGHT: _build_knight,
    chess.BISHOP: _build_bishop,
    chess.ROOK: _build_rook,
    chess.QUEEN: _build_queen,
    chess.KING: _build_king,
}


# -------------------------------------------------------------------------------- collision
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
    outline = _knight_silhouette(height, width)
    y_min, z_min, y_max, z_max = outline.bounds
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
