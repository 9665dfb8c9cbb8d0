"""Tests of twin.game.offline: the facts the offline explainer says about crafted moves."""

import chess
import pytest

from twin.game.engine import Evaluation
from twin.game.errors import GameError
from twin.game.offline import OfflineExplainer, material
from twin.game.prompt import prompt


def _explain(fen, uci=None, evaluation=None, future=()):
    board = chess.Board(fen)
    move = chess.Move.from_uci(uci) if uci else None
    line = [chess.Move.from_uci(u) for u in future]
    return OfflineExplainer().explain(prompt("explain the move", board, move, evaluation, line,
                                             []))


def test_a_capture_names_what_was_taken_and_what_it_leaves_hanging():
    text = _explain("r1bqkbnr/pppp1ppp/2n5/4p3/4P3/5N2/PPPP1PPP/RNBQKB1R w KQkq - 2 3", "f3e5")
    assert "White plays Nxe5: the knight goes from f3 to e5." in text
    assert "It captures the black pawn." in text
    assert "the white knight on e5 can now be taken for free" in text  # Nc6xe5
    assert "White is ahead by 1 pawn of material." in text


@pytest.mark.parametrize("fen, uci, said", [
    ("4k3/8/8/8/8/8/8/R3K3 w - - 0 1", "a1a8", "It gives check."),
    ("6k1/5ppp/8/8/8/8/8/R5K1 w - - 0 1", "a1a8", "It is checkmate."),
    ("r3k2r/8/8/8/8/8/8/R3K2R w KQkq - 0 1", "e1g1", "White castles kingside with O-O"),
    ("r3k2r/8/8/8/8/8/8/R3K2R b KQkq - 0 1", "e8c8", "Black castles queenside with O-O-O"),
    ("8/P7/8/8/8/8/8/k6K w - - 0 1", "a7a8q", "The pawn promotes to a queen."),
    ("4k3/8/8/3pP3/8/8/8/4K3 w - d6 0 1", "e5d6", "It takes the pawn en passant."),
    ("4k3/8/8/r7/8/8/8/2B1K3 w - - 0 1", "c1d2",
     "It attacks the black rook on a5, which nothing defends."),
])
def test_each_kind_of_move_is_said(fen, uci, said):
    assert said in _explain(fen, uci)


def test_a_quiet_move_says_no_capture_check_or_threat():
    text = _explain(chess.STARTING_FEN, "g1f3")
    assert text.startswith("White plays Nf3")
    for word in ("captures", "check", "attacks", "free"):
        assert word not in text
    assert "Material is level." in text


def test_the_engines_verdict_and_line_are_read_out():
    evaluation = Evaluation(cp=-80, mate=None, pv=(), depth=14, seconds=0.5)
    text = _explain(chess.STARTING_FEN, None, evaluation, ("e2e4", "e7e5", "g1f3", "b8c6"))
    assert text.startswith("White is to move.")
    assert "The engine rates the position -0.80 (White's win probability 43 %)." in text
    assert "The engine expects e4, e5 and Nf3 next." in text  # three moves of the line


def test_material_counts_pawns_for_white():
    assert material(chess.Board()) == 0
    assert material(chess.Board("4k3/8/8/8/8/8/8/R3K3 w - - 0 1")) == 5
    assert material(chess.Board("q3k3/8/8/8/8/8/8/R3K3 w - - 0 1")) == -4


@pytest.mark.parametrize("bad", [{"fen": "not a fen"}, {"fen": chess.STARTING_FEN, "move": "Ke5"}])
def test_an_unusable_prompt_is_one_line(bad):
    with pytest.raises(GameError) as caught:
        OfflineExplainer().explain(bad)
    assert "\n" not in str(caught.value)
