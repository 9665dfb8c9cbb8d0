"""Reading a board in a game: which position, of those one move can reach, the image shows.

In a game the robot knows the position before the move: the one it recognized (and checked) at
the last turn, never the simulator's truth. What the board can show next is that position or
one of its legal successors. :func:`read_successor` scores every candidate under the
classifiers' two-stage model (:func:`twin.perception.decode.label_log_likelihoods`: ``log(1 -
p_occ)`` for an empty square, ``log(p_occ) + log(p_piece)`` for a piece) and accepts the most
probable one only when

* the image does not contradict it: the *gap* of a square is how much likelier (natural log)
  its best label is than the candidate's, the whole label on the squares the move changes, the
  occupancy alone on the others (there the robot knows which piece stands: a piece type misread
  is no contradiction, and it is the same in every candidate, so it cannot favour one); the
  largest gap must stay within ``max_square_gap`` (9.2, 10,000 to 1) and the second largest
  within ``max_second_gap`` (6.9, 1,000 to 1; see the constants for the measurements), and
* no other candidate comes close: the runner-up is at least ``min_margin`` less likely.

Otherwise the reading is *unsure*, with the reason; the game reads again (another view, another
exposure) and halts when no reading is sure. A board that no single legal move explains (two
moves, a piece knocked over) shows as a large gap on the squares concerned, so the check of
:mod:`twin.perception.legality` keeps its meaning: the decoder only chooses among the positions
the check would accept, and refuses to choose when the image does not say clearly which.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import chess
import numpy as np

from twin.board_geometry import square_centres_board
from twin.perception.decode import label_log_likelihoods
from twin.perception.fen import class_to_piece

__all__ = ["MAX_SQUARE_GAP", "MAX_SECOND_GAP", "MIN_MARGIN", "TALL_PIECES", "HIDDEN_GAP",
           "Candidate", "SuccessorReading", "front_squares", "read_successor"]

#: A candidate is contradicted where one square's best label is this much likelier than the
#: candidate's (natural log: 10,000 to 1) ...
MAX_SQUARE_GAP = 9.2
#: ... or where two squares each are this much likelier (1,000 to 1). Measured on the 200
#: validation boards of the shipped classifiers' data set, the true position's largest gap
#: stays below 7.3 and its second below 3.4, and in the games tall pieces made the empty
#: squares behind them look 99 % occupied, one or two at a time (f8 behind a king on f7; d7
#: and another behind a queen on d6 and a king on e6). A board one move cannot explain (two
#: moves, a piece gone) changes two squares or more, and the occupancy classifier reads 97 % of
#: occupied and 99 % of empty squares beyond 1,000 to 1 (the same boards): such a board is
#: caught about 96 times in 100 by this rule alone.
MAX_SECOND_GAP = 6.9
#: The runner-up must be at least this much less likely than the best (natural log).
MIN_MARGIN = 4.6
#: Pieces that hide the square behind them (as the camera sees it): its crop shows their
#: heads, and the occupancy classifier reads it occupied. Measured in a game of the shipped
#: classifiers (seed 1 at Elo 2850): c8, empty behind a queen on c7, read occupied at log 9.7
#: to 11.9 in all three views.
TALL_PIECES = (chess.QUEEN, chess.KING)
#: The most an empty square behind a tall piece may count against a candidate (100 to 1): so
#: hidden, its occupancy is weak evidence.
HIDDEN_GAP = 4.6


@dataclass(frozen=True)
class Candidate:
    """One position the board may show.

    Attributes:
        move: The legal move that leads to it (None: the previous position, nothing moved).
        board: The position.
        log_likelihood: Its log-likelihood under the classifiers.
        worst_gap: The largest gap over the squares (see the module; 0: every square reads as
            the candidate has it).
        worst_square: Where that gap is.
        second_gap: The second largest.
    """

    move: chess.Move | None
    board: chess.Board
    log_likelihood: float
    worst_gap: float
    worst_square: chess.Square
    second_gap: float = 0.0


@dataclass(frozen=True)
class SuccessorReading:
    """The decision of :func:`read_successor`.

    Attributes:
        sure: Whether ``best`` is accepted.
        best: The most probable candidate.
        runner_up: The next one (None when there is a single candidate).
        reason: Why the reading is unsure (empty when sure).
        evidence: Each candidate's log-likelihood (its move's UCI; ``None``: nothing moved),
            earlier readings' included: what a next reading of the same board adds to.
    """

    sure: bool
    best: Candidate
    runner_up: Candidate | None
    reason: str = ""
    evidence: dict = field(default_factory=dict, compare=False)

    @property
    def margin(self) -> float:
        return (float("inf") if self.runner_up is None
                else self.best.log_likelihood - self.runner_up.log_likelihood)

    def to_dict(self) -> dict:
        def name(c: Candidate | None):
            if c is None:
                return None
            return "no change" if c.move is None else c.move.uci()
        return {"sure": self.sure, "best": name(self.best), "runner_up": name(self.runner_up),
                "margin": None if self.runner_up is None else round(self.margin, 2),
                "worst_gap": round(self.best.worst_gap, 2),
                "second_gap": round(self.best.second_gap, 2),
                "worst_square": chess.square_name(self.best.worst_square), "reason": self.reason}


def _labels(board: chess.BaseBoard, column: dict[chess.Piece, int]) -> np.ndarray:
    labels = np.zeros(64, np.int64)
    for sq, piece in board.piece_map().items():
        labels[sq] = column[piece]
    return labels


def front_squares(camera_xy: Sequence[float]) -> np.ndarray:
    """Return, per square, its neighbour towards the camera (-1: none, at the board's edge).

    Towards the camera is along the board axis on which the camera stands further from the
    square's centre (board frame, metres; rank 1 at negative y, the a-file at negative x).
    """
    centres = square_centres_board()
    d = np.asarray(camera_xy, float)[:2] - centres
    front = np.full(64, -1, np.int64)
    for sq in range(64):
        f, r = chess.square_file(sq), chess.square_rank(sq)
        if abs(d[sq, 1]) >= abs(d[sq, 0]):
            r += 1 if d[sq, 1] > 0 else -1
        else:
            f += 1 if d[sq, 0] > 0 else -1
        if 0 <= f < 8 and 0 <= r < 8:
            front[sq] = chess.square(f, r)
    return front


def read_successor(occupancy: np.ndarray, pieces: np.ndarray, classes: Sequence[str],
                   previous: chess.Board, *, include_previous: bool = True,
                   max_square_gap: float = MAX_SQUARE_GAP,
                   max_second_gap: float = MAX_SECOND_GAP,
                   min_margin: float = MIN_MARGIN,
                   prior: dict | None = None,
                   camera_xy: Sequence[float] | None = None) -> SuccessorReading:
    """Choose the position the image shows among ``previous`` and its legal successors.

    Args:
        occupancy: (64,) occupancy probabilities.
        pieces: (64, 12) piece probabilities (zero rows on squares the piece classifier did
            not see: a piece there is as unlikely as a probability of 1e-9 makes it).
        classes: The piece classes of ``pieces``' columns.
        previous: The position before the move (the robot's own, checked, reading).
        include_previous: Whether "nothing moved" is a candidate.
        prior: The ``evidence`` of earlier readings of the same board (other views, other
            exposures): their log-likelihoods are added to this reading's before the most
            probable candidate and the margin are taken, as if the readings' errors were
            independent. The contradiction (the gaps) is judged on this reading alone.
        camera_xy: Where the camera stands, board frame (m). Given, an empty square whose
            neighbour towards the camera holds a tall piece (:data:`TALL_PIECES`) in the
            candidate counts against it at most :data:`HIDDEN_GAP`.
    """
    ll = label_log_likelihoods(np.asarray(occupancy, float), np.asarray(pieces, float))
    best_label = ll.max(axis=1)
    # Occupancy alone: log(1 - p) for empty, log(p) for occupied (the piece term left out).
    p_occ = np.clip(np.asarray(occupancy, float), 1e-9, 1 - 1e-9)
    occ_ll = np.stack([np.log1p(-p_occ), np.log(p_occ)], axis=1)
    best_occ = occ_ll.max(axis=1)
    column = {class_to_piece(c): 1 + i for i, c in enumerate(classes)}
    rows = np.arange(64)
    before = _labels(previous, column)
    front = None if camera_xy is None else front_squares(camera_xy)
    tall = np.zeros(len(column) + 1, bool)
    for piece, col in column.items():
        tall[col] = piece.piece_type in TALL_PIECES
    candidates: list[Candidate] = []
    moves: list[chess.Move | None] = [None] if include_previous else []
    moves += list(previous.legal_moves)
    for move in moves:
        board = previous.copy(stack=False)
        if move is not None:
            board.push(move)
        labels = _labels(board, column)
        per_square = ll[rows, labels]
        # Where the move changes nothing, the robot knows the piece: only whether the square
        # is occupied can contradict; where it changes, the whole label.
        changed = labels != before
        gaps = np.where(changed, best_label - per_square,
                        best_occ - occ_ll[rows, (labels > 0).astype(int)])
        if front is not None:
            hidden = (labels == 0) & (front >= 0) & tall[labels[np.maximum(front, 0)]]
            gaps = np.where(hidden, np.minimum(gaps, HIDDEN_GAP), gaps)
        order = np.argsort(gaps)
        worst = int(order[-1])
        key = None if move is None else move.uci()
        total = float(per_square.sum()) + (prior or {}).get(key, 0.0)
        candidates.append(Candidate(move, board, total, float(gaps[worst]), worst,
                                    float(gaps[order[-2]])))
    evidence = {None if c.move is None else c.move.uci(): c.log_likelihood for c in candidates}
    candidates.sort(key=lambda c: -c.log_likelihood)
    best = candidates[0]
    runner_up = candidates[1] if len(candidates) > 1 else None
    reading = SuccessorReading(True, best, runner_up, evidence=evidence)
    if best.worst_gap > max_square_gap or best.second_gap > max_second_gap:
        what = "no change" if best.move is None else previous.san(best.move)
        return SuccessorReading(False, best, runner_up,
                                f"the board contradicts every position one move can reach: the "
                                f"likeliest, {what}, is contradicted on "
                                f"{chess.square_name(best.worst_square)} (log gap "
                                f"{best.worst_gap:.1f})", evidence)
    if reading.margin < min_margin:
        def name(c):
            return "no change" if c.move is None else previous.san(c.move)
        return SuccessorReading(False, best, runner_up,
                                f"the board does not say clearly which: {name(best)} or "
                                f"{name(runner_up)} (log margin {reading.margin:.1f})", evidence)
    return reading
