"""Captured pieces standing beside the board, as people leave them (the wide domain's clutter).

:func:`draw_captured` takes the pieces a position has lost (the starting set less what stands on
the board; promoted pieces count as the pawns they were) and stands each colour's in a loose row
along one side of the board: its left or right edge, or the far edge (away from the robot),
each row a few millimetres to a few centimetres off the board, the pieces turned at random.
The right-hand row keeps to the far half of that side, clear of the robot's capture box. Rows
stop where their side ends: pieces left over stay in the box under the table. No MuJoCo here:
:class:`twin.datagen.apply.Stage` stands the pieces on the table from these parameters, and the
labels mark them as occluders (they are on no square).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import chess
import numpy as np

from twin import config
from twin.core.piece_classes import START_COUNTS

#: The sides a row may stand along (board frame): where it runs, from and to (m along the edge).
SIDES = {"left": (-0.22, 0.22), "right": (0.06, 0.22), "far": (-0.22, 0.22)}
#: Gap between the board's edge and a row's pieces (m), and between neighbours in a row.
EDGE_GAP = (0.005, 0.02)
NEIGHBOUR_GAP = (0.003, 0.015)
#: How far a piece strays from its row's line (m, either way).
ROW_JITTER = 0.004


@dataclass
class CapturedParams:
    """One captured piece standing on the table.

    Attributes:
        symbol: Its FEN symbol.
        pos: World (x, y) of its axis (m).
        yaw: Its turn about the vertical (rad).
        side: The board side its row stands along (:data:`SIDES`).
    """

    symbol: str
    pos: list[float]
    yaw: float
    side: str


def captured_pieces(board: chess.Board) -> dict[chess.Color, list[chess.Piece]]:
    """Return each colour's captured pieces: the starting set less what stands on the board.

    A promoted piece stands for the pawn it was: a side with two queens has lost one pawn
    fewer and no queen.
    """
    out: dict[chess.Color, list[chess.Piece]] = {}
    for color in chess.COLORS:
        present = {t: len(board.pieces(t, color)) for t in chess.PIECE_TYPES}
        promoted = sum(max(0, present[t] - START_COUNTS[t]) for t in chess.PIECE_TYPES)
        lost = []
        for piece_type in chess.PIECE_TYPES:
            missing = START_COUNTS[piece_type] - present[piece_type]
            if piece_type == chess.PAWN:
                missing -= promoted
            lost += [chess.Piece(piece_type, color)] * max(0, missing)
        out[color] = lost
    return out


def _row(rng: np.random.Generator, pieces: list[chess.Piece], side: str,
         width_scale: float, board_scale: float) -> list[tuple]:
    """Lay pieces in a row along a side: (piece, board-frame x, y, yaw) of those that fit."""
    start, end = (board_scale * v for v in SIDES[side])
    along = start + float(rng.uniform(0.0, 0.03))
    edge = board_scale * config.BOARD_SIZE / 2 + float(rng.uniform(*EDGE_GAP))
    out = []
    for piece in pieces:
        radius = config.PIECE_DIMENSIONS[piece.piece_type][1] / 2 * width_scale
        if along + 2 * radius > end:
            break
        centre = along + radius
        across = edge + radius + float(rng.uniform(-ROW_JITTER, ROW_JITTER))
        x, y = {"left": (-across, centre), "right": (across, centre), "far": (centre, across)}[side]
        out.append((piece, x, y, float(rng.uniform(-math.pi, math.pi))))
        along += 2 * radius + float(rng.uniform(*NEIGHBOUR_GAP))
    return out


def draw_captured(rng: np.random.Generator, board: chess.Board, board_pose: list[float],
                  share: float, width_scale: float = 1.0,
                  board_scale: float = 1.0) -> list[CapturedParams]:
    """Draw where a position's captured pieces stand beside the board (see the module).

    Args:
        rng: The image's generator.
        board: The position.
        board_pose: (x, y, yaw) of the board (world, m and rad).
        share: Share of images that show them (the others show none).
        width_scale: The widest width scale of the image's pieces
            (:mod:`twin.datagen.piece_stretch`, times the board's scale): the rows' spacing
            follows it.
        board_scale: The board's size as a share of the robot's: the sides grow with it.
    """
    if share <= 0 or rng.random() >= share:
        return []
    lost = captured_pieces(board)
    sides = [str(s) for s in rng.choice(list(SIDES), size=2, replace=False)]
    bx, by, yaw = board_pose
    c, s = math.cos(yaw), math.sin(yaw)
    out = []
    for color, side in zip(chess.COLORS, sides):
        pieces = list(lost[color])
        rng.shuffle(pieces)
        for piece, x, y, turn in _row(rng, pieces, side, width_scale, board_scale):
            out.append(CapturedParams(piece.symbol(), [bx + c * x - s * y, by + s * x + c * y],
                                      turn, side))
    return out
