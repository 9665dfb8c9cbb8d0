"""Boards of other sizes in people's photos: squares of 45-60 mm instead of the robot's 50 mm.

:func:`draw_square_size` draws an image's square size: for a person's photo where the range is
open, the robot's otherwise (its own views show its own board). The whole print (border,
coordinates, markers) scales about the board's centre, and with it the pieces
(:func:`twin.datagen.apply.piece_scale`), the captured pieces' rows
(:mod:`twin.datagen.captured`) and the labels' corners and grid
(:func:`twin.perception.projection.project_board`'s ``scale``); :func:`make_room` moves the
distractors, whose regions are drawn for the robot's board, out of a larger one's way. No
MuJoCo here.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from twin import config


def draw_square_size(rng: np.random.Generator, square_size: tuple[float, float],
                     view: str) -> float:
    """Return the square size (m) of an image's board; no draw from ``rng`` unless it is a
    person's photo (``view`` ``"photo"``) and the range is open."""
    lo, hi = square_size
    if view != "photo" or lo == hi == config.SQUARE_SIZE:
        return config.SQUARE_SIZE
    return float(rng.uniform(lo, hi))


def make_room(distractors: Sequence, board_pose: Sequence[float], board_scale: float) -> None:
    """Move the distractors (anything with a ``pos`` list) out by as much as a larger board
    grows, away from its centre along each axis they lie beyond it on."""
    grow = (board_scale - 1.0) * config.BOARD_SIZE / 2
    if grow <= 0:
        return
    centre = np.asarray(board_pose[:2], dtype=float)
    for d in distractors:
        away = np.asarray(d.pos[:2]) - centre
        beyond = np.abs(away) > config.BOARD_SIZE / 2
        d.pos[:2] = (np.asarray(d.pos[:2]) + np.sign(away) * beyond * grow).tolist()
