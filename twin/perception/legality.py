"""The real robot's two-step legality check of a recognized position (SPEC, "Perception").

A recognized image gives only the piece placement (the board part of a FEN). The check has two
steps:

1. :func:`check_position`: the placement, completed to a position by :func:`placement_to_board`,
   must be a valid chess position (one king a side, no pawn on a back rank, material that
   promotions can explain, the side not to move not in check, ...). If it is not, the outcome is
   :class:`Retry`: the robot captures again with another exposure, then from a side view.
2. :func:`explain_change`: the recognized placement must follow from the previous position by
   one legal move (castling, en passant and every promotion, under-promotion included: the real
   robot could not see a human's promotion, the twin does). The outcome is :class:`MoveFound`,
   :class:`NoChange`, or :class:`Halt` (stop and wait for the operator).

Both steps are pure python-chess; a placement that cannot be parsed at all raises
:class:`~twin.errors.RecognitionInputError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import chess

from twin.errors import RecognitionInputError

__all__ = [
    "Valid",
    "Retry",
    "PositionCheck",
    "MoveFound",
    "NoChange",
    "Halt",
    "MoveOutcome",
    "parse_placement",
    "placement_to_board",
    "check_position",
    "moves_giving",
    "differing_squares",
    "explain_change",
]

_COLOR = {chess.WHITE: "White", chess.BLACK: "Black"}


# ------------------------------------------------------------------------------------------
# Outcomes
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Valid:
    """Step 1 passed: the recognized position is a valid chess position.

    Attributes:
        board: The position that was checked.
    """

    board: chess.Board


@dataclass(frozen=True)
class Retry:
    """Step 1 failed: capture again (another exposure, then a side view).

    Attributes:
        reasons: Readable reasons, one per problem found, in python-chess's status order.
        status: The python-chess status flags behind the reasons.
    """

    reasons: tuple[str, ...]
    status: chess.Status = chess.STATUS_VALID


PositionCheck = Valid | Retry


@dataclass(frozen=True)
class MoveFound:
    """Step 2 passed: exactly one legal move explains the change.

    Attributes:
        move: The move (python-chess encoding: castling as king to g/c file in standard chess).
        san: The move in standard algebraic notation, in the previous position.
        board_after: The previous position (with its move stack) after the move.
    """

    move: chess.Move
    san: str
    board_after: chess.Board


@dataclass(frozen=True)
class NoChange:
    """The recognized placement is the previous position's: nobody has moved yet."""


@dataclass(frozen=True)
class Halt:
    """Step 2 failed: stop and wait for the operator.

    Attributes:
        reason: Readable explanation for the operator.
        differing_squares: Squares (python-chess numbering, ascending) whose content differs
            between the previous position and the recognized placement.
        candidates: The legal moves that all give the recognized placement when the change is
            ambiguous; empty when no legal move gives it.
    """

    reason: str
    differing_squares: tuple[chess.Square, ...]
    candidates: tuple[chess.Move, ...] = ()


MoveOutcome = MoveFound | NoChange | Halt


# ------------------------------------------------------------------------------------------
# Placement -> position
# ------------------------------------------------------------------------------------------
def parse_placement(placement: str | chess.BaseBoard) -> chess.BaseBoard:
    """Read a piece placement.

    Args:
        placement: The board part of a FEN (``"rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR"``),
            or a board whose placement is taken (side to move and rights are ignored).

    Returns:
        A new :class:`chess.BaseBoard` with that placement.

    Raises:
        RecognitionInputError: The text is not a piece placement (a full FEN included: pass
            only its first field).
    """
    if isinstance(placement, chess.BaseBoard):
        return chess.BaseBoard(placement.board_fen())
    if not isinstance(placement, str):
        raise RecognitionInputError(
            f"expected a piece placement string or a chess board, got {type(placement).__name__}"
        )
    text = placement.strip()
    if " " in text:
        raise RecognitionInputError(
            f"expected only the piece placement (the first FEN field), got {placement!r}"
        )
    try:
        return chess.BaseBoard(text)
    except ValueError as exc:
        raise RecognitionInputError(f"unparsable piece placement {placement!r}: {exc}") from exc


def _kept_castling_rights(previous: chess.Board, board: chess.Board) -> chess.Bitboard:
    """The castling rights of ``previous`` whose king and rook have not left their squares."""
    kept = chess.BB_EMPTY
    for rook in chess.SquareSet(previous.castling_rights):
        piece = previous.piece_at(rook)
        king = previous.king(piece.color) if piece is not None else None
        if (king is not None and board.piece_at(rook) == piece
                and board.piece_at(king) == previous.piece_at(king)):
            kept |= chess.BB_SQUARES[rook]
    board.castling_rights = kept
    return board.clean_castling_rights()


def placement_to_board(
    placement_fen: str | chess.BaseBoard,
    *,
    turn: chess.Color | None = None,
    previous: chess.Board | None = None,
) -> chess.Board:
    """Complete a recognized piece placement to a position.

    * Side to move: ``turn`` if given, else the opposite of ``previous.turn`` (a move was made).
    * When ``previous`` is given, the side to move flipped and exactly one legal move from
      ``previous`` gives the placement, castling rights, en passant square and halfmove clock
      are those after that move.
    * Otherwise castling rights are those of ``previous`` whose king and rook are still on the
      squares they had there (and that :meth:`chess.Board.clean_castling_rights` allows), with
      no en passant square and a halfmove clock of 0 (no image shows it); if neither placement
      nor turn changed, ``previous``'s own en passant square and clock.
    * Without a previous position: every castling right the placement allows (the game's start
      has them all), no en passant square, clocks 0 and 1.
    * The fullmove number follows ``previous`` (one more after Black's move).

    Args:
        placement_fen: The recognized placement (first FEN field), or a board.
        turn: Side to move (``chess.WHITE`` / ``chess.BLACK``); default: ``not previous.turn``.
        previous: The last known position, if any; its chess960 flag is kept.

    Returns:
        A new board (empty move stack).

    Raises:
        RecognitionInputError: Unparsable placement, or neither ``turn`` nor ``previous`` given.
    """
    base = parse_placement(placement_fen)
    placement = base.board_fen()
    if turn is None:
        if previous is None:
            raise RecognitionInputError(
                "the side to move is needed when there is no previous position")
        turn = not previous.turn
    board = chess.Board(None, chess960=previous.chess960 if previous is not None else False)
    board.set_board_fen(placement)
    board.turn = bool(turn)
    if previous is None:
        board.castling_rights = chess.BB_RANK_1 | chess.BB_RANK_8
        board.castling_rights = board.clean_castling_rights()
        return board
    board.castling_rights = _kept_castling_rights(previous, board)
    if board.turn == previous.turn:
        if placement == previous.board_fen():
            board.ep_square = previous.ep_square
            board.halfmove_clock = previous.halfmove_clock
    else:
        moves = moves_giving(previous, placement)
        if len(moves) == 1:
            after = previous.copy(stack=False)
            after.push(moves[0])
            board.castling_rights = after.castling_rights
            board.ep_square = after.ep_square
            board.halfmove_clock = after.halfmove_clock
    board.fullmove_number = previous.fullmove_number + (
        1 if previous.turn == chess.BLACK and board.turn == chess.WHITE else 0
    )
    return board


# ------------------------------------------------------------------------------------------
# Step 1: a valid position
# ------------------------------------------------------------------------------------------
def _names(squares: chess.SquareSet | list[chess.Square]) -> str:
    return ", ".join(chess.square_name(s) for s in squares)


def _promotions_needed(board: chess.Board, color: chess.Color) -> int:
    """Pieces beyond the start material, each of which a pawn must have been promoted to.

    The same count as python-chess's own material rule (bishops counted per square colour).
    """
    ours = board.occupied_co[color]
    extra = 0
    for mask, allowed in ((board.kings, 1), (board.queens, 1), (board.rooks, 2),
                          (board.knights, 2), (board.bishops & chess.BB_LIGHT_SQUARES, 1),
                          (board.bishops & chess.BB_DARK_SQUARES, 1)):
        extra += max(chess.popcount(mask & ours) - allowed, 0)
    return extra


def _material_reasons(board: chess.Board, color: chess.Color) -> list[str]:
    """Readable reasons why one side has more material than eight pawns can explain."""
    ours = board.occupied_co[color]
    pawns = chess.popcount(board.pawns & ours)
    pieces = chess.popcount(ours)
    name = _COLOR[color]
    reasons = []
    if pawns > 8:
        reasons.append(f"{name} has {pawns} pawns (at most 8)")
    if pieces > 16:
        reasons.append(f"{name} has {pieces} pieces (at most 16)")
    if not reasons:
        counts = {t: chess.popcount(board.pieces_mask(t, color)) for t in chess.PIECE_TYPES}
        listing = ", ".join(
            f"{n} {chess.piece_name(t)}{'s' if n != 1 else ''}"
            for t, n in counts.items() if n and t != chess.KING
        )
        reasons.append(f"{name}'s material ({listing}) is more than promotions of "
                       f"{8 - pawns} missing pawn{'s' if 8 - pawns != 1 else ''} can explain")
    return reasons


def _status_reasons(board: chess.Board, status: chess.Status) -> list[str]:
    reasons: list[str] = []
    if status & chess.STATUS_EMPTY_BOARD:
        reasons.append("the board is empty")
    for color in chess.COLORS:
        kings = chess.popcount(board.pieces_mask(chess.KING, color))
        if status & chess.STATUS_MISSING_KING and kings == 0:
            reasons.append(f"no {_COLOR[color].lower()} king")
        if status & chess.STATUS_TOO_MANY_KINGS and kings > 1:
            reasons.append(f"{kings} {_COLOR[color].lower()} kings "
                           f"({_names(board.pieces(chess.KING, color))})")
    if status & chess.STATUS_PAWNS_ON_BACKRANK:
        squares = chess.SquareSet(board.pawns & chess.BB_BACKRANKS)
        reasons.append(f"pawn on a back rank ({_names(squares)})")
    if status & chess.STATUS_INVALID_CASTLING_RIGHTS:
        reasons.append("castling rights that the king and rook squares do not allow")
    if status & chess.STATUS_INVALID_EP_SQUARE:
        reasons.append("an en passant square that no double pawn push explains")
    if status & chess.STATUS_OPPOSITE_CHECK:
        reasons.append(f"{_COLOR[not board.turn]} is in check, but {_COLOR[board.turn]} is to move")
    if status & chess.STATUS_IMPOSSIBLE_CHECK:
        reasons.append(f"{_COLOR[board.turn]} is in check by checkers that no move can produce "
                       f"({_names(board.checkers())})")
    if status & chess.STATUS_TOO_MUCH_MATERIAL:
        for color in chess.COLORS:
            if _promotions_needed(board, color) + chess.popcount(
                    board.pieces_mask(chess.PAWN, color)) > 8:
                reasons.extend(_material_reasons(board, color))
    if status & chess.STATUS_VARIANT:
        reasons.append("invalid for the board's variant")
    known = (chess.STATUS_EMPTY_BOARD | chess.STATUS_MISSING_KING | chess.STATUS_TOO_MANY_KINGS
             | chess.STATUS_PAWNS_ON_BACKRANK | chess.STATUS_INVALID_CASTLING_RIGHTS
             | chess.STATUS_INVALID_EP_SQUARE | chess.STATUS_OPPOSITE_CHECK
             | chess.STATUS_IMPOSSIBLE_CHECK | chess.STATUS_TOO_MUCH_MATERIAL
             | chess.STATUS_VARIANT)
    if status & ~known:
        reasons.append(f"python-chess status flags {int(status & ~known):#x}")
    return reasons


def check_position(board: chess.Board) -> PositionCheck:
    """Step 1: whether a recognized position is a valid chess position.

    The verdict is python-chess's :meth:`chess.Board.status`; each flag is turned into a
    readable reason naming the side and squares concerned.

    Args:
        board: The recognized position (see :func:`placement_to_board`).

    Returns:
        :class:`Valid` with the board, or :class:`Retry` with the reasons.
    """
    status = board.status()
    if status == chess.STATUS_VALID:
        return Valid(board)
    return Retry(tuple(_status_reasons(board, status)), status)


# ------------------------------------------------------------------------------------------
# Step 2: a legal move
# ------------------------------------------------------------------------------------------
def differing_squares(a: chess.BaseBoard, b: chess.BaseBoard) -> tuple[chess.Square, ...]:
    """Squares (ascending) whose content differs between two placements."""
    return tuple(s for s in chess.SQUARES if a.piece_at(s) != b.piece_at(s))


def _bitboards(board: chess.BaseBoard) -> tuple[chess.Bitboard, ...]:
    return (board.occupied_co[chess.WHITE], board.occupied_co[chess.BLACK], board.pawns,
            board.knights, board.bishops, board.rooks, board.queens, board.kings)


def moves_giving(previous: chess.Board, placement: str | chess.BaseBoard) -> list[chess.Move]:
    """Every legal move from ``previous`` whose result has the given placement.

    Args:
        previous: The position before the move (left unchanged).
        placement: The placement after it (first FEN field, or a board).

    Returns:
        The moves, in python-chess's generation order (empty, one, or, in principle, several).

    Raises:
        RecognitionInputError: Unparsable placement.
    """
    target = _bitboards(parse_placement(placement))
    changed = chess.BB_EMPTY
    for a, b in zip(_bitboards(previous), target):
        changed |= a ^ b
    if not changed:
        return []
    board = previous.copy(stack=False)
    found = []
    for move in board.legal_moves:
        # Every move changes its from square or (castling encoded king-takes-rook) its to square.
        if not (chess.BB_SQUARES[move.from_square] | chess.BB_SQUARES[move.to_square]) & changed:
            continue
        board.push(move)
        if _bitboards(board) == target:
            found.append(move)
        board.pop()
    return found


def _hint(previous: chess.Board, target: str) -> str:
    """A short guess for the operator at what happened, or an empty string."""
    other = previous.copy(stack=False)
    other.turn = not other.turn
    other.ep_square = None
    wrong_side = moves_giving(other, target) if other.is_valid() else []
    if wrong_side:
        return (f"; it is {_COLOR[other.turn]}'s move {other.san(wrong_side[0])}, "
                f"but {_COLOR[previous.turn]} is to move")
    board = previous.copy(stack=False)
    for first in list(board.legal_moves):
        san = board.san(first)
        board.push(first)
        second = moves_giving(board, target)
        if second:
            return f"; it looks like two moves, {san} then {board.san(second[0])}"
        board.pop()
    return ""


def explain_change(
    previous: chess.Board, recognized_placement: str | chess.BaseBoard
) -> MoveOutcome:
    """Step 2: the legal move that turns the previous position into the recognized placement.

    Args:
        previous: The last known position (left unchanged).
        recognized_placement: The recognized placement (first FEN field) or a board (only its
            placement is used).

    Returns:
        :class:`NoChange` if the placement is the previous one; :class:`MoveFound` if exactly one
        legal move gives it; otherwise :class:`Halt`, listing the squares that differ and, if
        several moves give the placement (impossible in standard chess and in Chess960 with
        python-chess's move generation, handled all the same), those moves.

    Raises:
        RecognitionInputError: Unparsable placement.
    """
    recognized = parse_placement(recognized_placement)
    target = recognized.board_fen()
    if target == previous.board_fen():
        return NoChange()
    differing = differing_squares(previous, recognized)
    moves = moves_giving(previous, target)
    if len(moves) == 1:
        move = moves[0]
        san = previous.san(move)
        after = previous.copy()
        after.push(move)
        return MoveFound(move, san, after)
    if moves:
        sans = ", ".join(previous.san(m) for m in moves)
        return Halt(f"ambiguous change: {len(moves)} legal moves give the recognized placement "
                    f"({sans})", differing, tuple(moves))
    return Halt(f"no legal move of {_COLOR[previous.turn]} gives the recognized placement "
                f"(squares that differ: {_names(list(differing))})" + _hint(previous, target),
                differing)
