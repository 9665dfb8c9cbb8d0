"""Tests of twin.game.prompt: the paper's dictionary and chat messages on crafted positions."""

import json

import chess
import pytest

from twin.game.engine import Evaluation
from twin.game.explain import SYSTEM_MESSAGE, evaluation_text, messages, prompt
from twin.game.prompt import KEYS

ITALIAN = "r1bqkbnr/pppp1ppp/2n5/4p3/4P3/5N2/PPPP1PPP/RNBQKB1R w KQkq - 2 3"


def _moves(*ucis):
    return [chess.Move.from_uci(u) for u in ucis]


def test_the_dictionary_has_the_papers_keys_with_san_values():
    board = chess.Board(ITALIAN)
    line = _moves("f1b5", "a7a6", "b5a4")
    evaluation = Evaluation(cp=35, mate=None, pv=tuple(line), depth=14, seconds=0.4)
    got = prompt("analyze the next move", board, line[0], evaluation, line,
                 _moves("e2e4", "e7e5", "g1f3", "b8c6"))
    assert tuple(got) == KEYS == ("question", "fen", "move", "evaluation", "future", "history")
    assert got["question"] == "analyze the next move"
    assert got["fen"] == ITALIAN
    assert got["move"] == "Bb5"
    assert got["evaluation"].startswith("+0.35") and "53 %" in got["evaluation"]
    assert got["future"] == ["a6", "Ba4"]  # the line after the move, its first move dropped
    assert got["history"] == ["e4", "e5", "Nf3", "Nc6"]


def test_a_board_given_after_the_move_is_stepped_back():
    board = chess.Board()
    for uci in ("e2e4", "d7d5", "e4d5"):
        board.push_uci(uci)
    got = prompt("explain the last move", board, board.peek(), None, _moves("d8d5"),
                 list(board.move_stack))
    assert got["fen"].split()[:2] == ["rnbqkbnr/ppp1pppp/8/3p4/4P3/8/PPPP1PPP/RNBQKBNR", "w"]
    assert got["move"] == "exd5" and got["future"] == ["Qxd5"]
    assert got["evaluation"] is None and got["history"] == ["e4", "d5", "exd5"]


def test_moves_that_do_not_replay_fall_back_to_uci():
    board = chess.Board(ITALIAN)  # no move stack: the history cannot be replayed from here
    got = prompt("explain", board, None, None, _moves("e1e8"), _moves("e2e4", "e2e4"))
    assert got["move"] is None
    assert got["future"] == ["e1e8"] and got["history"] == ["e2e4", "e2e4"]


@pytest.mark.parametrize("evaluation, text", [
    (Evaluation(None, 3, (), 20, 1.0), "mate in 3 for White"),
    (Evaluation(None, -2, (), 20, 1.0), "mate in 2 for Black"),
    (Evaluation(-150, None, (), 20, 1.0), "-1.50 (White's win probability 37 %)"),
    (Evaluation(0, None, (), 20, 1.0), "+0.00 (White's win probability 50 %)"),
])
def test_an_evaluation_reads_as_pawns_or_mate(evaluation, text):
    assert evaluation_text(evaluation) == text


def test_the_messages_are_the_system_message_then_the_dictionary_as_json():
    got = prompt("explain", chess.Board(), chess.Move.from_uci("e2e4"), None, [], [])
    system, user = messages(got)
    assert system == {"role": "system", "content": SYSTEM_MESSAGE}
    assert user["role"] == "user" and json.loads(user["content"]) == got
