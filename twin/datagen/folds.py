"""Folds in a board that is kept folded: the creases of a roll-up vinyl or folding paper board.

A board that folds in half shows one crease across its middle (between ranks 4 and 5, or files
d and e); one that folds in quarters shows both. In a photo a crease is a thin line, lighter
where it catches the light or has lost its ink, darker where its ridge casts a shadow. The scene
holds one thin, flat, half-transparent strip per crease on the board's top face
(:func:`twin.datagen.props.add_props`, parked when unused); :func:`draw_folds` draws, for one
image, which creases show and how (off the centre line by a few millimetres, 1-3 mm wide,
lighter or darker); :class:`twin.datagen.apply.Stage` sets them. The board itself stays flat.
Solid wooden boards (``wood_dark``) do not fold. No MuJoCo here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: The creases: along the board's x axis (between ranks 4 and 5) and along its y axis (between
#: files d and e); the strips' geom and material names in the scene.
CREASES = ("ranks", "files")
#: Board looks that do not fold (solid wood).
RIGID_LOOKS = ("wood_dark",)
#: Width (m), offset from the centre line (m, either way) and opacity of a crease.
WIDTH = (0.001, 0.003)
OFFSET = 0.003
LIGHT_ALPHA = (0.15, 0.40)
DARK_ALPHA = (0.12, 0.30)
#: Half the strip's thickness (m) and the gap under it, above the board's top face.
HALF_THICKNESS = 0.0001
LIFT = 0.0001


def crease_name(crease: str) -> str:
    """Return the geom (and material) name of a crease strip."""
    return f"dg_fold_{crease}"


@dataclass
class FoldParams:
    """One crease that shows.

    Attributes:
        crease: Which (:data:`CREASES`).
        offset: Its distance from the board's centre line (m, board frame).
        width: Its width (m).
        rgba: Its colour and opacity (white: lighter, black: darker).
    """

    crease: str
    offset: float
    width: float
    rgba: list[float]


def draw_folds(rng: np.random.Generator, share: float, look: str) -> list[FoldParams]:
    """Draw the creases of one image: none in ``1 - share`` of the images or on a rigid board,
    else the one crease of a board folded in half (half the time) or both of one folded in
    quarters."""
    if share <= 0 or rng.random() >= share or look in RIGID_LOOKS:
        return []
    shown = [CREASES[int(rng.integers(2))]] if rng.random() < 0.5 else list(CREASES)
    out = []
    for crease in shown:
        light = rng.random() < 0.5
        alpha = float(rng.uniform(*(LIGHT_ALPHA if light else DARK_ALPHA)))
        grey = 1.0 if light else 0.0
        out.append(FoldParams(crease, float(rng.uniform(-OFFSET, OFFSET)),
                              float(rng.uniform(*WIDTH)), [grey, grey, grey, alpha]))
    return out
