"""The offline explainer: what an LLM would be told, said in plain sentences without one.

The real robot asks GPT-4 (SPEC, "Engine and interaction"). The twin's default needs no network
and no key: it reads the prompt dictionary (:mod:`twin.game.prompt`) back into a python-chess
board and says the facts a partner wants to hear, each as a short sentence for the speech queue:
the move with its piece and squares, a capture and what was taken, castling, promotion, check or
mate, the opponent's pieces it attacks that nobody defends, the mover's own pieces left hanging,
the material balance, the engine's evaluation and the next moves of its line.
"""

from __future__ import annotations

import chess

from twin.game.errors import GameError

#: Conventional piece values in pawns, for the material balance.
PIECE_VALUES = {chess.PAWN: 1, chess.KNIGHT: 3, chess.BISHOP: 3, chess.ROOK: 5, chess.QUEEN: 9,
                chess.KING: 0}
#: How many moves of the engine's line are read out.
FUTURE_MOVES = 3


def _side(color: chess.Color) -> str:
    return "White" if color == chess.WHITE else "Black"


def _piece(piece: chess.Piece) -> str:
    return f"{_side(piece.color).lower()} {chess.piece_name(piece.piece_type)}"


def material(board: chess.Board) -> int:
    """White's material minus Black's, in pawns."""
    return sum(PIECE_VALUES[p.piece_type] * (1 if p.color == chess.WHITE else -1)
               for p in board.piece_map().values())


def _material_sentence(board: chess.Board) -> str:
    balance = material(board)
    if balance == 0:
        return "Material is level."
    unit = "pawn" if abs(balance) == 1 else "pawns"
    return f"{_side(balance > 0)} is ahead by {abs(balance)} {unit} of material."


def _hanging(board: chess.Board, owner: chess.Color) -> list[chess.Square]:
    """Squares of ``owner``'s pieces (not the king) attacked by the other side, undefended."""
    return [square for square, piece in board.piece_map().items()
            if piece.color == owner and piece.piece_type != chess.KING
            and board.is_attacked_by(not owner, square) and not board.is_attacked_by(owner, square)]


def _names(board: chess.Board, squares: list[chess.Square]) -> str:
    names = [f"the {_piece(board.piece_at(s))} on {chess.square_name(s)}" for s in squares]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def move_sentences(before: chess.Board, move: chess.Move) -> list[str]:
    """The facts of ``move`` played in ``before``, one short sentence each."""
    mover = before.turn
    piece = before.piece_at(move.from_square)
    san = before.san(move)
    if before.is_castling(move):
        wing = "kingside" if before.is_kingside_castling(move) else "queenside"
        said = [f"{_side(mover)} castles {wing} with {san}, tucking the king away."]
    else:
        said = [f"{_side(mover)} plays {san}: the {chess.piece_name(piece.piece_type)} goes "
                f"from {chess.square_name(move.from_square)} to "
                f"{chess.square_name(move.to_square)}."]
    if before.is_en_passant(move):
        said.append("It takes the pawn en passant.")
    elif before.is_capture(move):
        taken = before.piece_at(move.to_square)
        said.append(f"It captures the {_piece(taken)}.")
    if move.promotion:
        said.append(f"The pawn promotes to a {chess.piece_name(move.promotion)}.")
    after = before.copy(stack=False)
    after.push(move)
    if after.is_checkmate():
        said.append("It is checkmate.")
    elif after.is_check():
        said.append("It gives check.")
    elif after.is_stalemate():
        said.append("It is stalemate.")
    threatened = _hanging(after, not mover)
    if threatened:
        said.append(f"It attacks {_names(after, threatened)}, which nothing defends.")
    exposed = _hanging(after, mover)
    if exposed:
        said.append(f"But {_names(after, exposed)} can now be taken for free.")
    return said


class OfflineExplainer:
    """Explains from the prompt dictionary alone: python-chess facts and the engine's line."""

    def explain(self, prompt_dict: dict) -> str:
        try:
            board = chess.Board(prompt_dict["fen"])
        except (KeyError, ValueError) as error:
            raise GameError(f"cannot explain: the prompt has no usable fen ({error})") from None
        said: list[str] = []
        after = board
        if prompt_dict.get("move"):
            try:
                move = board.parse_san(prompt_dict["move"])
            except ValueError:
                raise GameError(f"cannot explain: {prompt_dict['move']} is no legal move in "
                                f"{prompt_dict['fen']}") from None
            said += move_sentences(board, move)
            after = board.copy(stack=False)
            after.push(move)
        else:
            said.append(f"{_side(board.turn)} is to move.")
        said.append(_material_sentence(after))
        if prompt_dict.get("evaluation"):
            said.append(f"The engine rates the position {prompt_dict['evaluation']}.")
        future = list(prompt_dict.get("future") or [])[:FUTURE_MOVES]
        if future:
            line = future[0] if len(future) == 1 else ", ".join(future[:-1]) + " and " + future[-1]
            said.append(f"The engine expects {line} next.")
        return " ".join(said)
