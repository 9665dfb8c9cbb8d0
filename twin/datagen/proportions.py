"""An image's piece proportions: a set-wide width and height scale, and each type's own height.

What :class:`twin.datagen.piece_stretch.PieceShapes` stretches the scene's piece meshes to;
drawn by :func:`twin.datagen.randomize.draw_params`. No MuJoCo here (the data set's settings,
which training reads, import the ranges).
"""

from __future__ import annotations

import chess
import numpy as np

#: The piece meshes of the scene, by name (:func:`twin.scenes.builder._add_piece_assets`).
PIECE_MESHES = tuple(chess.piece_name(t) for t in chess.PIECE_TYPES)
#: Spread of the further height scale of each piece type, on top of the set-wide one.
TYPE_HEIGHT_SPREAD = 0.04


def draw_proportions(rng: np.random.Generator, width: tuple[float, float],
                     height: tuple[float, float]) -> dict[str, list[float]]:
    """Draw one image's proportions: piece name -> [width scale, height scale].

    Empty (the set's compiled shapes, and no draw from ``rng``) when both ranges are (1, 1).
    """
    if tuple(width) == (1.0, 1.0) and tuple(height) == (1.0, 1.0):
        return {}
    w = float(rng.uniform(*width))
    h = float(rng.uniform(*height))
    spread = rng.uniform(1 - TYPE_HEIGHT_SPREAD, 1 + TYPE_HEIGHT_SPREAD, size=len(PIECE_MESHES))
    return {name: [w, h * float(k)] for name, k in zip(PIECE_MESHES, spread)}
