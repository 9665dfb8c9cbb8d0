"""The paper's prompt wrapper: a system message and one dictionary describing the moment.

The real robot (SPEC, "Engine and interaction") answers "explain the last move" or "analyze the
next move" by sending an LLM a system message, then the question and a dictionary with the keys
question, fen, move, evaluation, future (the engine's line) and history. The dictionary is built
here from python-chess objects, with moves as SAN where they replay legally (the notation a
person reads aloud), so that any explainer, the offline one or an LLM, gets the same facts.

``fen`` is always the position in which ``move`` is (or was) played: a board given after the move
is stepped back one ply. ``future`` is the line expected after ``move``.
"""

from __future__ import annotations

import json
from collections.abc import Iterable

import chess

from twin.game.engine import Evaluation

#: In the spirit of the paper's: the robot speaks to the person it plays, briefly.
SYSTEM_MESSAGE = (
    "You are a chess-playing robot arm sitting across the board from a human partner. "
    "You explain moves to your partner in plain spoken language: short sentences, at most "
    "five of them, no lists, no symbols that cannot be read aloud. "
    "You receive a JSON dictionary with the partner's question, the position as FEN (the "
    "position in which the move is played), the move in SAN, the chess engine's evaluation "
    "from White's point of view with White's win probability, the engine's expected "
    "continuation (future) and the game's moves so far (history). "
    "Trust the engine's evaluation and line; do not invent moves that are not in them. "
    "Say what the move does, what it threatens, and what the engine expects next."
)

#: The keys of the prompt dictionary, in the paper's order.
KEYS = ("question", "fen", "move", "evaluation", "future", "history")


def evaluation_text(evaluation: Evaluation | None) -> str | None:
    """An evaluation as a person says it: "+0.35 (White's win probability 53 %)", "mate in 3
    for Black"; None without an evaluation."""
    if evaluation is None:
        return None
    if evaluation.mate is not None:
        if evaluation.mate == 0:
            return "checkmate"
        side = "White" if evaluation.mate > 0 else "Black"
        return f"mate in {abs(evaluation.mate)} for {side}"
    probability = evaluation.win_probability(chess.WHITE)
    return f"{evaluation.cp / 100:+.2f} (White's win probability {probability:.0f} %)"


def line_san(board: chess.Board, moves: Iterable[chess.Move]) -> list[str] | None:
    """The moves as SAN played from ``board``, or None if one of them is illegal there."""
    board = board.copy(stack=False)
    names = []
    for move in moves:
        if not board.is_legal(move):
            return None
        names.append(board.san(move))
        board.push(move)
    return names


def _position_of(board: chess.Board, move: chess.Move | None) -> chess.Board:
    """The position ``move`` is played in: ``board`` itself, or one ply back if ``move`` is the
    move that led to it."""
    if move is not None and not board.is_legal(move) and board.move_stack \
            and board.peek() == move:
        before = board.copy()
        before.pop()
        return before
    return board


def _history_san(board: chess.Board, history: list[chess.Move]) -> list[str]:
    for start in (board.root(), chess.Board()):
        names = line_san(start, history)
        if names is not None:
            return names
    return [m.uci() for m in history]


def prompt(question: str, board: chess.Board, move: chess.Move | None,
           evaluation: Evaluation | None, future: list[chess.Move],
           history: list[chess.Move]) -> dict:
    """The paper's dictionary for one question.

    Args:
        question: What the person asked ("explain the last move").
        board: The position, before or just after ``move``.
        move: The move to explain (the last or the next one), or None.
        evaluation: The engine's evaluation (White's point of view), or None.
        future: The engine's line; a leading ``move`` is dropped, the rest follows it.
        history: The game's moves from its start (replayed from ``board.root()`` or the
            standard start for SAN; UCI where neither replays).
    """
    before = _position_of(board, move)
    after = before.copy(stack=False)
    move_name = None
    if move is not None:
        if before.is_legal(move):
            move_name = before.san(move)
            after.push(move)
        else:
            move_name = move.uci()
    future = list(future)
    if move is not None and future and future[0] == move:
        future = future[1:]
    future_names = line_san(after, future)
    return {
        "question": question,
        "fen": before.fen(),
        "move": move_name,
        "evaluation": evaluation_text(evaluation),
        "future": future_names if future_names is not None else [m.uci() for m in future],
        "history": _history_san(board, list(history)),
    }


def messages(prompt_dict: dict) -> list[dict]:
    """The chat messages of one question: the system message, then the dictionary as JSON."""
    return [{"role": "system", "content": SYSTEM_MESSAGE},
            {"role": "user", "content": json.dumps(prompt_dict, ensure_ascii=False)}]
