"""Staunton No. 4 chess pieces, generated in code with trimesh: the public mesh builders.

Every piece mesh is built in its own frame (metres, the flat base standing on z = 0, the axis
along +z, front along +y) from the proportions of :mod:`twin.core.piece_shapes`, scaled to SPEC's
height and base width (:data:`twin.config.PIECE_DIMENSIONS`).

Five pieces are turned profiles (:mod:`twin.assets.turned_pieces`): the pawn's ball and collar, the
rook's battlements, the bishop's mitre with its diagonal slit and a small ball, the queen's coronet
and ball, the king's cross. The knight (:mod:`twin.assets.knight`) is a horse head (the side
silhouette extruded, with a stepped bevel) on a turned base. Booleans use the ``manifold`` engine
(:mod:`twin.assets.piece_profiles`), so every mesh is watertight. The pieces' collision primitives
for physics and grasping are pure geometry: :func:`twin.core.piece_collision.piece_collision`.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import chess
import numpy as np
import trimesh

from twin.assets.knight import build_knight
from twin.assets.turned_pieces import build_bishop, build_king, build_pawn, build_queen, build_rook
from twin.config import PIECE_DIMENSIONS
from twin.core.piece_shapes import check_piece_type

#: Distance (m) within which measure_mesh counts a vertex as part of the footprint.
FOOTPRINT_BAND = 0.003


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


def piece_mesh(piece_type: int) -> trimesh.Trimesh:
    """Return the visual mesh of a piece (a copy; the cached original stays untouched).

    Args:
        piece_type: python-chess piece type (``chess.PAWN`` .. ``chess.KING``).

    Returns:
        A watertight mesh in metres, the base on z = 0, the axis along +z, front along +y.
    """
    check_piece_type(piece_type)
    return _cached_piece_mesh(piece_type).copy()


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


@functools.lru_cache(maxsize=None)
def _cached_piece_mesh(piece_type: int) -> trimesh.Trimesh:
    return build_piece_mesh(piece_type)


def build_piece_mesh(piece_type: int) -> trimesh.Trimesh:
    """Build a piece's mesh from scratch (no cache)."""
    check_piece_type(piece_type)
    height, width = PIECE_DIMENSIONS[piece_type]
    mesh = BUILDERS[piece_type](height, width)
    if mesh.volume < 0:
        mesh.invert()
    return mesh


#: Piece type -> builder of its mesh from the piece's height and base width.
BUILDERS = {
    chess.PAWN: build_pawn,
    chess.KNIGHT: build_knight,
    chess.BISHOP: build_bishop,
    chess.ROOK: build_rook,
    chess.QUEEN: build_queen,
    chess.KING: build_king,
}
