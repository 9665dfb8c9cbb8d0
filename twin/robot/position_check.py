"""Which positions the robot plays from: only those a game of chess can reach.

A move is carried out from a position python-chess calls valid (:meth:`chess.Board.status` is
``STATUS_VALID``): one king a side, the side not to move not in check, no pawn on the first or
last rank, castling and en-passant rights the placement explains, no more material than a game
allows. Anything else (two white kings, Black to move with White in check...) is refused with
:class:`~twin.robot.errors.UnreachablePositionError`, naming what is wrong and python-chess's
status flags, before a scene is built. Rendering and the data generator draw any placement;
this check is for playing (``twin move`` and the game).

Pure chess logic: importing this module loads neither MuJoCo nor OpenCV.
"""

from __future__ import annotations

import chess

from twin.robot.errors import UnreachablePositionError

#: What each python-chess status flag means, in words.
STATUS_PHRASES: dict[chess.Status, str] = {
    chess.STATUS_EMPTY_BOARD: "the board is empty",
    chess.STATUS_MISSING_KING: "a side has no king",
    chess.STATUS_TOO_MANY_KINGS: "a side has more than one king",
    chess.STATUS_PAWNS_ON_BACKRANK: "a pawn stands on the first or last rank",
    chess.STATUS_INVALID_CASTLING_RIGHTS: "castling rights without king and rook on their squares",
    chess.STATUS_INVALID_EP_SQUARE: "an en-passant square no double pawn step explains",
    chess.STATUS_OPPOSITE_CHECK: "the side not to move is in check",
    chess.STATUS_IMPOSSIBLE_CHECK: "a check no last move can give",
    chess.STATUS_TOO_MUCH_MATERIAL: "more pieces than a game allows",
    chess.STATUS_VARIANT: "a position of a chess variant",
}


def status_flags(board: chess.Board) -> list[str]:
    """Return the names of python-chess's status flags set for a board (empty: valid)."""
    status = board.status()
    return [flag.name for flag in chess.Status if flag and status & flag and flag.name]


def _kings(board: chess.Board, wrong: bool) -> str:
    """Name the sides with no king (``wrong`` False) or with several (True)."""
    counts = {name: len(board.pieces(chess.KING, colour))
              for name, colour in (("White", chess.WHITE), ("Black", chess.BLACK))}
    if wrong:
        return ", ".join(f"{name} has {n} kings" for name, n in counts.items() if n > 1)
    return ", ".join(f"{name} has no king" for name, n in counts.items() if n == 0)


def status_problems(board: chess.Board) -> list[str]:
    """Return what makes a position unreachable, one phrase per status flag (empty: valid)."""
    status = board.status()
    problems = []
    for flag in chess.Status:
        if not (flag and status & flag):
            continue
        phrase = STATUS_PHRASES.get(flag, str(flag.name).lower().replace("_", " "))
        if flag == chess.STATUS_TOO_MANY_KINGS:
            phrase = _kings(board, True) or phrase
        elif flag == chess.STATUS_MISSING_KING:
            phrase = _kings(board, False) or phrase
        problems.append(phrase)
    return problems


def require_reachable(board: chess.Board) -> None:
    """Raise unless a game of chess can reach the position (see the module docstring).

    Raises:
        UnreachablePositionError: If python-chess's status of the board is not valid; the
            message gives the FEN, what is wrong and the status flags.
    """
    if board.is_valid():
        return
    raise UnreachablePositionError(
        f"no game reaches the position {board.fen()}: {'; '.join(status_problems(board))} "
        f"(python-chess status {'|'.join(status_flags(board))})")
