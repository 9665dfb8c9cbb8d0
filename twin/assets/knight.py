"""The knight's mesh: a horse head on a turned base.

The base is revolved like the other pieces' (:mod:`twin.assets.piece_profiles`) up to a plinth;
the head is the smoothed side silhouette (:func:`twin.core.piece_shapes.knight_silhouette`, nose
towards +y) extruded across x, with a thicker inset core for a stepped bevel, joined to the base
with a boolean union.
"""

from __future__ import annotations

import chess
import numpy as np
import trimesh
from shapely.geometry import MultiPolygon, Polygon

from twin.assets.piece_profiles import quarter, revolve, stem, union
from twin.core.piece_shapes import (
    KNIGHT_BEVEL_INSET,
    KNIGHT_CORE_THICKNESS,
    KNIGHT_HEAD_THICKNESS,
    KNIGHT_PLINTH_RADIUS,
    KNIGHT_PLINTH_ROUND,
    KNIGHT_PLINTH_TOP_Z,
    KNIGHT_PLINTH_Z,
    knight_silhouette,
)


def build_knight(height: float, width: float) -> trimesh.Trimesh:
    """The knight: a turned base with a plinth, and the horse head (nose towards +y)."""
    base_r = width / 2
    band, profile = stem(chess.KNIGHT, width)
    plinth = (KNIGHT_PLINTH_RADIUS * base_r, KNIGHT_PLINTH_Z * height)
    plinth_top = KNIGHT_PLINTH_TOP_Z * height
    rounding = KNIGHT_PLINTH_ROUND * base_r
    upper = np.vstack(
        (
            quarter((band.radius, band.z_high), plinth, "v"),
            [[plinth[0], plinth_top - rounding]],
            quarter((plinth[0], plinth_top - rounding), (plinth[0] - rounding, plinth_top), "v"),
            [[0.0, plinth_top]],
        )
    )
    base = revolve(np.vstack((profile, upper)))
    return union([base, *_knight_head(height, width)])


def _knight_outline(height: float, width: float) -> Polygon:
    """The smoothed side silhouette in (y, z), its top rescaled to the piece height."""
    return Polygon(knight_silhouette(height, width))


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
    outline = _knight_outline(height, width)
    core = outline.buffer(-KNIGHT_BEVEL_INSET * width, join_style=2)
    if isinstance(core, MultiPolygon):
        core = max(core.geoms, key=lambda g: g.area)
    return [
        _extrude_side(outline, KNIGHT_HEAD_THICKNESS * width),
        _extrude_side(core, KNIGHT_CORE_THICKNESS * width),
    ]

