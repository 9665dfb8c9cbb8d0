"""The real robot's move code: a UCI move followed by five 0/1 flags.

SPEC ("Motion"): the flags are, in order, hop, capture, castling, en passant and promotion;
``g1f310000`` is a knight move that must hop. An ordinary move has a 4-character UCI move, so its
code has 9 characters. A promotion's UCI move has 5 characters (``e7e8q``: the promoted piece's
letter last), so its code has 10 (``d7c8q01001``: a promotion with capture). The flags follow
python-chess: an en passant capture is also a capture (``e5d601010``), castling is written with
the king's move (``e1g100100`` would be a castling without hop; the twin's castling always hops,
see :mod:`twin.core.hop`).
"""

from __future__ import annotations

from dataclasses import dataclass

import chess

from twin.errors import MoveCodeError
from twin.core.hop import needs_hop, require_legal

FLAG_NAMES = ("hop", "capture", "castling", "en_passant", "promotion")
"""The five flags in the order in which they follow the UCI move."""


@dataclass(frozen=True)
class MoveCode:
    """A chess move with the five flags that tell the robot how to carry it out.

    Attributes:
        move: The move (python-chess); a promotion carries its piece type.
        hop: The piece is lifted over the others instead of slid.
        capture: A piece is taken (removed to the capture box first); true for en passant too.
        castling: The move is a castling (``move`` is the king's move).
        en_passant: The move is an en passant capture.
        promotion: The move is a promotion (a reserve piece is placed).
    """

    move: chess.Move
    hop: bool
    capture: bool
    castling: bool
    en_passant: bool
    promotion: bool

    @property
    def flags(self) -> str:
        """The five flags as a string of 0 and 1, e.g. ``"10000"``."""
        return "".join("1" if getattr(self, name) else "0" for name in FLAG_NAMES)

    def __str__(self) -> str:
        """Return the code: the UCI move followed by the flags (9 or, for promotions, 10 chars)."""
        return self.move.uci() + self.flags


def encode(board: chess.Board, move: chess.Move, *, hop: bool | None = None) -> MoveCode:
    """Return the move code of a legal move.

    Args:
        board: The position before the move.
        move: A legal move in that position.
        hop: The hop flag; None (default) decides it with :func:`twin.core.hop.needs_hop`.

    Raises:
        IllegalMoveError: The move is not legal on the board (the message names the move and the
            FEN).
    """
    require_legal(board, move)
    return MoveCode(
        move=move,
        hop=needs_hop(board, move) if hop is None else bool(hop),
        capture=board.is_capture(move),
        castling=board.is_castling(move),
        en_passant=board.is_en_passant(move),
        promotion=move.promotion is not None,
    )


def encode_uci(board: chess.Board, uci: str, *, hop: bool | None = None) -> MoveCode:
    """Return the move code of a legal move given in UCI notation (e.g. ``"g1f3"``).

    Args:
        board: The position before the move.
        uci: The move in UCI notation.
        hop: The hop flag; None (default) decides it from the board.

    Raises:
        MoveCodeError: ``uci`` is not a UCI move.
        IllegalMoveError: The move is not legal on the board.
    """
    return encode(board, _parse_uci(uci, context=f"UCI move {uci!r}"), hop=hop)


def decode(code: str) -> MoveCode:
    """Parse a move code.

    The code is the UCI move (4 characters, or 5 for a promotion) followed by five flags, each
    ``0`` or ``1``. The promotion flag must agree with the UCI move: set exactly when the move
    names a promoted piece (so a 10-character code always has the flag set). The move's legality
    is not checked: a code carries no position.

    Args:
        code: The move code, e.g. ``"g1f310000"`` or ``"e7e8q00001"``.

    Raises:
        MoveCodeError: The code has the wrong length, a flag that is not 0 or 1, a move that is
            not UCI, or a promotion flag that disagrees with the move; the message says which.
    """
    if not isinstance(code, str):
        raise MoveCodeError(f"move code must be a string, not {type(code).__name__}")
    if len(code) not in (9, 10):
        raise MoveCodeError(
            f"move code {code!r} has {len(code)} characters; expected 9 (a 4-character UCI move"
            " and 5 flags) or 10 (a 5-character UCI promotion and 5 flags)"
        )
    uci, flag_chars = code[:-5], code[-5:]
    flags = {}
    for index, (name, char) in enumerate(zip(FLAG_NAMES, flag_chars)):
        if char not in "01":
            raise MoveCodeError(
                f"move code {code!r}: flag {index + 1} ({name}) is {char!r}; flags must be 0 or 1"
            )
        flags[name] = char == "1"
    move = _parse_uci(uci, context=f"move code {code!r}")
    if flags["promotion"] != (move.promotion is not None):
        if move.promotion is None:
            problem = "has the promotion flag set but its move names no promoted piece"
        else:
            problem = "names a promoted piece but has the promotion flag clear"
        raise MoveCodeError(f"move code {code!r} {problem}")
    return MoveCode(move=move, **flags)


def _parse_uci(uci: str, *, context: str) -> chess.Move:
    """Parse a UCI move of a board move (no null move, no drop, a sensible promotion)."""
    try:
        move = chess.Move.from_uci(uci)
    except (ValueError, IndexError) as error:
        raise MoveCodeError(f"{context}: {uci!r} is not a UCI move ({error})") from error
    if not move or move.drop is not None:
        raise MoveCodeError(f"{context}: {uci!r} is not a move of a piece on the board")
    if move.promotion is not None:
        if move.promotion in (chess.PAWN, chess.KING):
            name = chess.piece_name(move.promotion)
            raise MoveCodeError(f"{context}: a pawn cannot promote to a {name}")
        if chess.square_rank(move.to_square) not in (0, 7):
            raise MoveCodeError(f"{context}: a promotion must end on the first or last rank")
    return move
