"""Board-level decoding: the most probable placement that a chess game can reach.

:func:`twin.perception.fen.assemble_placement` decides every square on its own (chesscog's arg
max). A board is more than 64 independent squares, though: each side has exactly one king, at
most eight pawns, no pawn stands on rank 1 or 8, and pieces beyond the starting set (a second
queen, a third knight) need a promoted pawn each. :func:`decode_valid_placement` takes the same
per-square probabilities and returns the most probable placement under these constraints:

* every square's 13 labels (empty, or one of the 12 pieces) get a log-likelihood under the
  two-stage model, ``log(1 - p_occ)`` for empty and ``log(p_occ) + log(p_piece)`` for a piece;
* pawns on the back ranks are ruled out;
* each side's king goes to the square where a king costs least against that square's best
  other label (exact: the two choices only interact when both want the same square, and then
  both alternatives are compared);
* while a side has more than eight pawns, or more pieces than its pawns could have promoted to,
  the cheapest single-square change that lessens the excess is made (greedy).

The piece probabilities of a square the occupancy classifier calls empty with some margin rarely
matter: such a square decodes as empty whatever its pieces say, unless a king is placed there.
:func:`unclassified_squares_matter` tells when they cannot matter, so that a recognizer can run
the piece classifier on the squares above :data:`PIECE_SCREEN` only and on the others only when
needed (:class:`twin.perception.recognize.Recognizer`), with the very placement that classifying
all 64 squares gives.

What it cannot repair (kings next to each other, the side not to move in check) is left to
step 1 of the legality check (:func:`twin.perception.legality.check_position`), which still runs
on the decoded placement. A queen read as a king on a board that already has its king, or a
pawn read on the back rank, are the errors this fixes; a bishop read as a knight is not, unless
it breaks the counts.
"""

from __future__ import annotations

from typing import Sequence

import chess
import numpy as np

from twin.core.piece_classes import PIECE_CLASSES, START_COUNTS
from twin.errors import RecognitionInputError
from twin.perception.fen import (
    Recognition,
    probability_array,
    class_to_piece,
)

__all__ = ["DECODERS", "PIECE_SCREEN", "label_log_likelihoods", "decode_valid_placement",
           "unclassified_squares_matter"]

#: The decoders a recognizer can use: chesscog's per-square arg max, or the most probable valid
#: placement (this module).
DECODERS: tuple[str, ...] = ("argmax", "valid")

#: The ``valid`` decoder's screen: a recognizer runs the piece classifier first on the squares
#: whose occupancy probability reaches this, then on the others only if
#: :func:`unclassified_squares_matter` says that their piece probabilities could change the
#: decoded placement (which therefore never changes: the screen only saves time). Below 0.5,
#: where a square's best label other than a king is always "empty"; at 0.05 a square is left
#: out only when the occupancy classifier is at least 19 to 1 sure that it is empty.
PIECE_SCREEN = 0.05
#: Probabilities are clipped to this before the logarithm, so a 0 or 1 output stays comparable.
_EPS = 1e-9
#: The starting count of each promotable piece type (a side's set beyond the king and pawns).
_START_COUNT = {t: START_COUNTS[t] for t in (chess.QUEEN, chess.ROOK, chess.BISHOP, chess.KNIGHT)}


def label_log_likelihoods(occupancy: np.ndarray, pieces: np.ndarray) -> np.ndarray:
    """Return the (64, 1 + n_classes) log-likelihood of each square's labels.

    Column 0 is the empty square, column ``1 + c`` the piece class ``c``.

    Args:
        occupancy: (64,) probability that each square is occupied.
        pieces: (64, n_classes) piece class probabilities (of the square, given it is occupied).
    """
    p_occ = np.clip(occupancy, _EPS, 1.0 - _EPS)
    p_cls = np.clip(pieces, _EPS, 1.0)
    return np.concatenate([np.log1p(-p_occ)[:, None],
                           np.log(p_occ)[:, None] + np.log(p_cls)], axis=1)


def _side_excess(counts: dict[int, int]) -> int:
    """How far one side's piece counts are from what a game can reach (0: reachable)."""
    pawns = counts.get(chess.PAWN, 0)
    extras = sum(max(0, counts.get(t, 0) - n) for t, n in _START_COUNT.items())
    return max(0, pawns - 8) + max(0, extras + pawns - 8)


def _counts(labels: np.ndarray, label_pieces: list[chess.Piece | None], color: bool) -> dict[int, int]:
    counts: dict[int, int] = {}
    for label in labels:
        piece = label_pieces[label]
        if piece is not None and piece.color == color:
            counts[piece.piece_type] = counts.get(piece.piece_type, 0) + 1
    return counts


def _label_table(occupancy: np.ndarray, pieces: np.ndarray, classes: Sequence[str]):
    """Checked probabilities, the labels' log-likelihoods with back-rank pawns ruled out, the
    piece of each label, the king label of each side and the labels that are not kings."""
    class_pieces = [class_to_piece(c) for c in classes]
    if len(set(class_pieces)) != 12:
        raise RecognitionInputError(f"decoding needs the 12 distinct piece classes, got {tuple(classes)}")
    p_occ = probability_array("occupancy", occupancy, (64,))
    p_cls = probability_array("pieces", pieces, (64, 12))
    ll = label_log_likelihoods(p_occ, p_cls)
    label_pieces: list[chess.Piece | None] = [None, *class_pieces]

    back_ranks = [sq for sq in chess.SQUARES if chess.square_rank(sq) in (0, 7)]
    for label, piece in enumerate(label_pieces):
        if piece is not None and piece.piece_type == chess.PAWN:
            ll[back_ranks, label] = -np.inf

    king_labels = {p.color: i for i, p in enumerate(label_pieces)
                   if p is not None and p.piece_type == chess.KING}
    non_king = np.array([i for i in range(13) if i not in king_labels.values()])
    return p_occ, p_cls, ll, label_pieces, king_labels, non_king


def _king_gains(ll: np.ndarray, king_labels: dict[bool, int], non_king: np.ndarray
                ) -> dict[bool, np.ndarray]:
    """Each side's gain of a king on each square over that square's best other label."""
    best_other = ll[:, non_king].max(axis=1)
    return {color: ll[:, label] - best_other for color, label in king_labels.items()}


def _place_kings(ll: np.ndarray, king_labels: dict[bool, int], non_king: np.ndarray
                 ) -> dict[bool, int]:
    """Return the square of each side's king (the two kings on different squares)."""
    gain = _king_gains(ll, king_labels, non_king)
    order = {color: np.argsort(-g, kind="stable") for color, g in gain.items()}
    w, b = int(order[chess.WHITE][0]), int(order[chess.BLACK][0])
    if w != b:
        return {chess.WHITE: w, chess.BLACK: b}
    w2, b2 = int(order[chess.WHITE][1]), int(order[chess.BLACK][1])
    if gain[chess.WHITE][w] + gain[chess.BLACK][b2] >= gain[chess.WHITE][w2] + gain[chess.BLACK][b]:
        return {chess.WHITE: w, chess.BLACK: b2}
    return {chess.WHITE: w2, chess.BLACK: b}


def decode_valid_placement(
    occupancy: np.ndarray,
    pieces: np.ndarray,
    *,
    classes: Sequence[str] = PIECE_CLASSES,
) -> Recognition:
    """Return the most probable placement with one king a side and reachable material.

    Args:
        occupancy: (64,) probability that each square is occupied.
        pieces: (64, len(classes)) piece class probabilities on every square (the piece
            classifier run on all 64 squares: a square the occupancy classifier doubts can only
            be given a piece it has probabilities for; zero rows are treated as "no piece").
        classes: The class of each column of ``pieces``, as FEN symbols or chesscog names.

    Returns:
        A :class:`~twin.perception.fen.Recognition` of the decoded placement (its
        ``square_probabilities`` are each chosen label's probability under the two-stage model).

    Raises:
        RecognitionInputError: Wrong shapes, values outside [0, 1], or classes that are not the
            12 distinct pieces.
    """
    p_occ, p_cls, ll, label_pieces, king_labels, non_king = _label_table(occupancy, pieces, classes)
    kings = _place_kings(ll, king_labels, non_king)
    labels = non_king[np.argmax(ll[:, non_king], axis=1)]
    for color, square in kings.items():
        labels[square] = king_labels[color]

    # Greedy repair of each side's counts: the cheapest change that lessens its excess, never
    # adding to the other side's.
    king_squares = set(kings.values())
    for _ in range(64):
        excess = {c: _side_excess(_counts(labels, label_pieces, c)) for c in (chess.WHITE, chess.BLACK)}
        if not any(excess.values()):
            break
        best: tuple[float, int, int] | None = None
        for square in range(64):
            current = label_pieces[labels[square]]
            if square in king_squares or current is None or not excess[current.color]:
                continue
            for label in non_king:
                if label == labels[square] or not np.isfinite(ll[square, label]):
                    continue
                trial = labels.copy()
                trial[square] = label
                new = {c: _side_excess(_counts(trial, label_pieces, c)) for c in excess}
                if new[current.color] >= excess[current.color] or new[not current.color] > excess[not current.color]:
                    continue
                cost = float(ll[square, labels[square]] - ll[square, label])
                if best is None or cost < best[0]:
                    best = (cost, square, int(label))
        if best is None:  # cannot happen: emptying a square always lessens an excess
            break
        labels[best[1]] = best[2]

    occupied = labels != 0
    board = chess.BaseBoard(None)
    board_map: dict[chess.Square, chess.Piece] = {}
    for square in np.flatnonzero(occupied):
        piece = label_pieces[labels[square]]
        board_map[int(square)] = piece
        board.set_piece_at(int(square), piece)
    square_probabilities = np.exp(ll[np.arange(64), labels])
    piece_probabilities = np.where(occupied, p_cls[np.arange(64), np.maximum(labels - 1, 0)], np.nan)
    for array in (occupied, square_probabilities, piece_probabilities):
        array.setflags(write=False)
    return Recognition(board.board_fen(), board_map, occupied, square_probabilities,
                       piece_probabilities)


def unclassified_squares_matter(
    occupancy: np.ndarray,
    pieces: np.ndarray,
    classified: np.ndarray,
    *,
    classes: Sequence[str] = PIECE_CLASSES,
) -> bool:
    """Whether the piece probabilities of the unclassified squares could change the decoding.

    :func:`decode_valid_placement` of ``(occupancy, pieces)`` with ``pieces`` known on the
    ``classified`` squares only (any values on the others, zero rows say) gives the placement it
    gives with the true probabilities of every square whenever this returns False; True means
    that it might not, and that the other squares should be classified too. The test is exact,
    not a heuristic:

    * an unclassified square whose occupancy ``p`` is below 0.5 decodes as empty unless a king
      goes there, since ``log(p) + log(p_piece) <= log(p) < log(1 - p)``; the repair only
      changes squares that hold a piece, so it never touches such a square;
    * a king there would gain at most ``log(p) - log(1 - p)`` over that square's best other
      label; when that bound is below the gain of each side's king on the square it is placed on
      among the classified ones (below the runner-up's, when both sides want the same square),
      no probabilities on the other squares could move a king.

    Args:
        occupancy: (64,) probability that each square is occupied.
        pieces: (64, 12) piece probabilities; only the ``classified`` rows are read.
        classified: (64,) bool, the squares the piece classifier has seen.
        classes: As in :func:`decode_valid_placement`.

    Raises:
        RecognitionInputError: As :func:`decode_valid_placement`, or a ``classified`` mask of
            another shape.
    """
    classified = np.asarray(classified, dtype=bool)
    if classified.shape != (64,):
        raise RecognitionInputError(f"classified must have shape (64,), got {classified.shape}")
    p_occ, _, ll, _, king_labels, non_king = _label_table(occupancy, pieces, classes)
    if classified.all():
        return False
    rest = ~classified
    if np.any(p_occ[rest] >= 0.5) or classified.sum() < 2:
        return True
    p = np.clip(p_occ[rest], _EPS, 1.0 - _EPS)
    bound = float(np.max(np.log(p) - np.log1p(-p)))
    gains = {color: g[classified] for color, g in _king_gains(ll, king_labels, non_king).items()}
    order = {color: np.argsort(-g, kind="stable") for color, g in gains.items()}
    rank = 0 if order[chess.WHITE][0] != order[chess.BLACK][0] else 1
    return any(bound >= gains[color][order[color][rank]] for color in gains)
