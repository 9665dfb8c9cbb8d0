"""A chess move as the robot carries it out: a short list of primitive steps.

SPEC ("Motion"): a captured piece is removed first (dropped into a box beside the board), then the
move; castling moves the king, then the rook (hop); en passant removes the passed pawn; a
promotion uses a reserve piece. The steps, in order:

* ordinary move: ``slide`` or ``hop`` of the piece;
* capture: ``remove`` of the captured piece, then the move;
* en passant: ``remove`` of the passed pawn from its own square, then the pawn's move;
* castling: the king's move, then the rook's (a hop: it passes over the king's new square);
* promotion: ``remove`` of a captured piece if any, ``remove`` of the pawn, then
  ``place_reserve`` of a reserve piece of the promoted type on the target square.

Whether a move slides or hops is decided by :func:`twin.core.hop.slide_obstacles` on the board as
it is at that step, after the earlier steps. Standard chess only (no Chess960 castling).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Literal

import chess

from twin.errors import PlanError
from twin.core.hop import (
    DEFAULT_CLEARANCE,
    captured_square,
    castling_squares,
    require_legal,
    slide_obstacles,
)

StepKind = Literal["slide", "hop", "remove", "place_reserve"]
_KINDS = ("slide", "hop", "remove", "place_reserve")


@dataclass(frozen=True)
class Step:
    """One primitive action of the robot.

    Attributes:
        kind: ``slide`` (grasp, push along the board, release), ``hop`` (lift over the other
            pieces), ``remove`` (take off the board into the capture box) or ``place_reserve``
            (set a reserve piece down on the board).
        piece: The piece handled.
        source: Its square, or None for a reserve piece.
        target: Its new square, or None for the capture box.
    """

    kind: StepKind
    piece: chess.Piece
    source: chess.Square | None
    target: chess.Square | None

    def __str__(self) -> str:
        source = "reserve" if self.source is None else chess.square_name(self.source)
        target = "box" if self.target is None else chess.square_name(self.target)
        return f"{self.kind} {self.piece.symbol()} {source}->{target}"


def plan_move(
    board: chess.Board, move: chess.Move, *, clearance: float = DEFAULT_CLEARANCE
) -> list[Step]:
    """Decompose a legal move into the robot's steps, in the order it carries them out.

    Args:
        board: The position before the move (left unchanged).
        move: A legal move in that position.
        clearance: Sweep radius in metres for the hop decisions (see
            :func:`twin.core.hop.slide_obstacles`).

    Returns:
        The steps; applying them with :func:`apply_steps` to ``board.piece_map()`` gives the
        piece map after ``board.push(move)``.

    Raises:
        IllegalMoveError: The move is not legal on the board.
    """
    require_legal(board, move)
    occupancy = board.piece_map()
    steps: list[Step] = []

    def remove(square: chess.Square) -> None:
        steps.append(Step("remove", occupancy.pop(square), square, None))

    def displace(source: chess.Square, target: chess.Square) -> None:
        if source == target:
            return
        blocked = slide_obstacles(occupancy, source, target, clearance=clearance)
        piece = occupancy.pop(source)
        steps.append(Step("hop" if blocked else "slide", piece, source, target))
        occupancy[target] = piece

    captured = captured_square(board, move)
    if captured is not None:
        remove(captured)
    if board.is_castling(move):
        (king_from, king_to), (rook_from, rook_to) = castling_squares(board, move)
        displace(king_from, king_to)
        displace(rook_from, rook_to)
    elif move.promotion is not None:
        remove(move.from_square)
        reserve = chess.Piece(move.promotion, board.turn)
        steps.append(Step("place_reserve", reserve, None, move.to_square))
    else:
        displace(move.from_square, move.to_square)
    return steps


def apply_steps(
    board_map: Mapping[chess.Square, chess.Piece], steps: Iterable[Step]
) -> dict[chess.Square, chess.Piece]:
    """Apply steps to a square -> piece map and return the new map (the input is not changed).

    Args:
        board_map: The pieces on the board, e.g. ``board.piece_map()``.
        steps: Steps as returned by :func:`plan_move`.

    Raises:
        PlanError: A step does not fit the board: its piece is not on its source square, its
            target square is occupied, or its squares do not fit its kind.
    """
    pieces = dict(board_map)
    for step in steps:
        if step.kind not in _KINDS:
            raise PlanError(f"step {step}: unknown kind {step.kind!r}")
        if step.kind == "place_reserve":
            if step.source is not None or step.target is None:
                raise PlanError(f"step {step}: a reserve piece comes from the reserve to a square")
        else:
            if step.source is None or pieces.get(step.source) != step.piece:
                raise PlanError(f"step {step}: {step.piece.symbol()} is not on its source square")
            if (step.kind == "remove") != (step.target is None):
                raise PlanError(f"step {step}: only a removal goes to the capture box")
            del pieces[step.source]
        if step.target is not None:
            if step.target in pieces:
                raise PlanError(f"step {step}: target square is occupied")
            pieces[step.target] = step.piece
    return pieces
