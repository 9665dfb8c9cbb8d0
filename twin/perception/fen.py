"""FEN assembly: per-square classifier outputs -> the recognized piece placement.

The recognizer runs two classifiers over square crops (SPEC, "Perception"): occupancy (empty or
occupied) on all 64 squares, then the 12-class piece classifier on the occupied ones. This module
turns their probabilities into a placement, as chesscog does: a square is occupied when its
occupancy probability is above the threshold (chesscog takes the arg max of [empty, occupied], so
a tie is empty), and an occupied square holds the most probable piece class.

Squares are indexed by python-chess square number (0 = a1, 1 = b1, ..., 63 = h8).

Class order (:mod:`twin.core.piece_classes`). :data:`PIECE_CLASSES` is the twin's order: the FEN symbols sorted by code point,
white (upper case) first: ``B K N P Q R b k n p q r``. chesscog's own classifiers name their
classes ``black_bishop ... white_rook`` and torchvision's ``ImageFolder`` sorts those names, so
chesscog's output order is black first (:data:`CHESSCOG_PIECE_CLASSES`,
``b k n p q r B K N P Q R``); pass ``classes=CHESSCOG_PIECE_CLASSES`` for a model trained that way.
:func:`class_to_piece` reads both spellings.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import chess
import numpy as np

from twin.core.piece_classes import PIECE_CLASSES
from twin.errors import RecognitionInputError

__all__ = [
    "DEFAULT_THRESHOLD",
    "Recognition",
    "class_to_piece",
    "piece_to_class",
    "class_index",
    "assemble_placement",
    "probability_array",
]

#: Occupancy probability above which a square is occupied.
DEFAULT_THRESHOLD = 0.5


def class_to_piece(name: str) -> chess.Piece:
    """Return the piece of a class name.

    Args:
        name: A FEN symbol (``"N"``, ``"q"``) or a chesscog class name (``"white_knight"``).

    Raises:
        RecognitionInputError: Not a piece class.
    """
    if isinstance(name, str) and "_" in name:
        color, _, piece_name = name.partition("_")
        if color in ("white", "black") and piece_name in chess.PIECE_NAMES[1:]:
            return chess.Piece(chess.PIECE_NAMES.index(piece_name), color == "white")
    elif isinstance(name, str) and len(name) == 1 and name in "PNBRQKpnbrqk":
        return chess.Piece.from_symbol(name)
    raise RecognitionInputError(f"not a piece class: {name!r}")


def piece_to_class(piece: chess.Piece) -> str:
    """Return the class name (FEN symbol) of a piece: a white knight -> ``"N"``."""
    return piece.symbol()


def class_index(piece: chess.Piece, classes: Sequence[str] = PIECE_CLASSES) -> int:
    """Return a piece's column in a (..., 12) class probability array with the given order."""
    pieces = [class_to_piece(c) for c in classes]
    try:
        return pieces.index(piece)
    except ValueError:
        raise RecognitionInputError(
            f"{piece!r} is not among the classes {tuple(classes)}") from None


@dataclass(frozen=True, eq=False)
class Recognition:
    """A recognized placement and how sure the classifiers were of each square.

    Attributes:
        placement_fen: The board part of the FEN.
        board_map: Occupied square -> piece.
        occupied: (64,) bool, the occupancy decision.
        square_probabilities: (64,) probability of each square's chosen label under the two-stage
            model: ``1 - p_occupied`` on an empty square, ``p_occupied * p_piece`` on an occupied
            one (``p_piece`` the chosen class's probability, as given).
        piece_probabilities: (64,) the chosen class's probability on occupied squares, NaN on
            empty ones.
    """

    placement_fen: str
    board_map: dict[chess.Square, chess.Piece]
    occupied: np.ndarray
    square_probabilities: np.ndarray
    piece_probabilities: np.ndarray

    def board(self) -> chess.BaseBoard:
        """Return the placement as a :class:`chess.BaseBoard`."""
        return chess.BaseBoard(self.placement_fen)

    def least_certain(self, count: int = 3) -> list[chess.Square]:
        """Return the ``count`` squares of lowest :attr:`square_probabilities`, lowest first."""
        order = np.argsort(self.square_probabilities, kind="stable")
        return [int(s) for s in order[:count]]


def probability_array(name: str, values: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """Return ``values`` as a float array of ``shape`` holding probabilities.

    Raises:
        RecognitionInputError: Another shape, non-finite values, or values outside [0, 1].
    """
    array = np.asarray(values, dtype=float)
    if array.shape != shape:
        raise RecognitionInputError(f"{name} must have shape {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise RecognitionInputError(f"{name} holds non-finite values")
    if array.min(initial=0.0) < 0.0 or array.max(initial=0.0) > 1.0:
        raise RecognitionInputError(f"{name} must be probabilities in [0, 1] (logits given?)")
    return array


def assemble_placement(
    occupancy: np.ndarray,
    pieces: np.ndarray,
    *,
    threshold: float = DEFAULT_THRESHOLD,
    classes: Sequence[str] = PIECE_CLASSES,
) -> Recognition:
    """Assemble the recognized placement from per-square probabilities.

    Args:
        occupancy: (64,) probability that each square is occupied.
        pieces: (64, len(classes)) class probabilities per square (rows need not sum to 1;
            rows of empty squares are ignored). A tie goes to the first class in ``classes``.
        threshold: A square is occupied when its occupancy probability is strictly above it.
        classes: The class of each column of ``pieces``, as FEN symbols or chesscog names.

    Returns:
        The :class:`Recognition`.

    Raises:
        RecognitionInputError: Wrong shapes, values outside [0, 1], a threshold outside [0, 1],
            or classes that are not distinct pieces.
    """
    class_pieces = [class_to_piece(c) for c in classes]
    if len(set(class_pieces)) != len(class_pieces):
        raise RecognitionInputError(f"repeated piece classes in {tuple(classes)}")
    if not 0.0 <= threshold <= 1.0:
        raise RecognitionInputError(f"threshold must be in [0, 1], got {threshold}")
    p_occ = probability_array("occupancy", occupancy, (64,))
    p_cls = probability_array("pieces", pieces, (64, len(class_pieces)))

    occupied = p_occ > threshold
    best = np.argmax(p_cls, axis=1)
    best_p = p_cls[np.arange(64), best]
    piece_probabilities = np.where(occupied, best_p, np.nan)
    square_probabilities = np.where(occupied, p_occ * best_p, 1.0 - p_occ)

    board = chess.BaseBoard(None)
    board_map: dict[chess.Square, chess.Piece] = {}
    for square in np.flatnonzero(occupied):
        piece = class_pieces[int(best[square])]
        board_map[int(square)] = piece
        board.set_piece_at(int(square), piece)
    for array in (occupied, square_probabilities, piece_probabilities):
        array.setflags(write=False)
    return Recognition(board.board_fen(), board_map, occupied, square_probabilities,
                       piece_probabilities)
