"""Tests of twin.game.engine: finding the engine, evaluations, strength, broken engines."""

import math
import os
import signal

import chess
import pytest

from twin import config
from twin.game import engine as engine_module
from twin.game.engine import Engine, Evaluation, find_engine, win_probability
from twin.game.errors import EngineError

#: White to move mates with Ra8; Black to move mates with Ra1.
WHITE_MATES_IN_ONE = "6k1/5ppp/8/8/8/8/8/R5K1 w - - 0 1"
BLACK_MATES_IN_ONE = "r5k1/8/8/8/8/8/5PPP/6K1 b - - 0 1"


@pytest.fixture(scope="module")
def stockfish(stockfish_path):
    with Engine(stockfish_path) as engine:
        yield engine


def _script(path, text):
    path.write_text("#!/bin/sh\n" + text + "\n")
    path.chmod(0o755)
    return path


def test_a_given_path_is_used_when_it_is_an_executable(tmp_path):
    binary = _script(tmp_path / "myengine", "exit 0")
    assert find_engine(str(binary)) == binary


@pytest.mark.parametrize("make", ["missing", "not executable"])
def test_a_bad_given_path_is_one_line_naming_it(tmp_path, make):
    path = tmp_path / "engine"
    if make == "not executable":
        path.write_text("#!/bin/sh\n")
        path.chmod(0o644)
    with pytest.raises(EngineError) as caught:
        find_engine(path)
    message = str(caught.value)
    assert str(path) in message and "\n" not in message


def test_stockfish_on_path_comes_before_the_games_directory(tmp_path, monkeypatch):
    (tmp_path / "bin").mkdir()
    on_path = _script(tmp_path / "bin" / "stockfish", "exit 0")
    games = tmp_path / "games"
    games.mkdir()
    _script(games / "stockfish", "exit 0")
    monkeypatch.setenv("PATH", str(tmp_path / "bin"))
    monkeypatch.setattr(engine_module, "FALLBACK_PATHS", (games / "stockfish",))
    assert find_engine() == on_path


def test_without_path_the_games_directory_is_searched(tmp_path, monkeypatch):
    games = tmp_path / "games"
    games.mkdir()
    binary = _script(games / "stockfish", "exit 0")
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    monkeypatch.setattr(engine_module, "FALLBACK_PATHS", (tmp_path / "nowhere", binary))
    assert find_engine() == binary


def test_no_engine_anywhere_says_how_to_install_one(tmp_path, monkeypatch):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setattr(engine_module, "FALLBACK_PATHS", (tmp_path / "stockfish",))
    with pytest.raises(EngineError, match="apt-get install stockfish.*--engine PATH"):
        find_engine()


def test_win_probability_is_even_at_zero_and_symmetric():
    assert win_probability(0) == pytest.approx(50.0)
    for cp in (35, 100, 400, 2999):
        assert win_probability(cp) + win_probability(-cp) == pytest.approx(100.0)
        assert win_probability(cp) > 50.0
    # The SPEC's formula at one point, written out: 100 / (1 + e^-(0.00368 * 100)).
    assert win_probability(100) == pytest.approx(100 / (1 + math.exp(-0.368)))
    assert win_probability(-10**6) == 0.0 and win_probability(10**6) == 100.0


def test_an_evaluation_gives_each_side_its_probability_and_none_for_mate():
    move = chess.Move.from_uci("e2e4")
    even = Evaluation(cp=120, mate=None, pv=(move,), depth=12, seconds=0.1)
    assert even.win_probability(chess.WHITE) == pytest.approx(win_probability(120))
    assert even.win_probability(chess.BLACK) == pytest.approx(win_probability(-120))
    assert Evaluation(None, 3, (), 10, 0.1).win_probability(chess.WHITE) is None
    assert even.as_dict() == {"cp": 120, "mate": None, "pv": ["e2e4"], "depth": 12,
                              "seconds": 0.1}


@pytest.mark.parametrize("fen, mate, move", [(WHITE_MATES_IN_ONE, 1, "a1a8"),
                                             (BLACK_MATES_IN_ONE, -1, "a8a1")])
def test_the_engine_finds_mate_in_one_scored_for_white(stockfish, fen, mate, move):
    board = chess.Board(fen)
    evaluation = stockfish.evaluate(board, depth=6)
    assert evaluation.cp is None and evaluation.mate == mate
    assert evaluation.pv[0].uci() == move and evaluation.depth >= 1
    best, before = stockfish.best_move(board, depth=6)
    assert best.uci() == move and before.pv[0] == best and before.mate == mate


def test_a_time_limit_or_a_depth_but_not_both(stockfish):
    board = chess.Board()
    evaluation = stockfish.evaluate(board, time_s=0.05)
    assert evaluation.cp is not None and abs(evaluation.cp) < 200 and evaluation.seconds < 2
    with pytest.raises(EngineError, match="not both"):
        stockfish.evaluate(board, depth=3, time_s=0.1)
    with pytest.raises(EngineError, match="game is over"):
        stockfish.best_move(chess.Board("R5k1/5ppp/8/8/8/8/8/6K1 b - - 1 1"), depth=3)


@pytest.mark.parametrize("asked, bound", [(100, "min"), (99999, "max")])
def test_a_strength_is_clamped_to_the_engines_range_and_applied(asked, bound, stockfish_path):
    with Engine(stockfish_path, elo=asked) as weak:
        option = weak.options["UCI_Elo"]
        assert weak.elo == getattr(option, bound)
        assert weak.config["UCI_Elo"] == weak.elo and weak.config["UCI_LimitStrength"] is True
        move, _ = weak.best_move(chess.Board(), depth=2)
        assert move in chess.Board().legal_moves


def test_the_defaults_are_one_thread_and_the_configs_hash(stockfish):
    assert stockfish.config["Threads"] == config.ENGINE_THREADS
    assert stockfish.config["Hash"] == config.ENGINE_HASH_MB


@pytest.mark.parametrize("body", ["exit 1", "echo hello; exit 0"])
def test_a_binary_that_is_no_uci_engine_is_one_line_naming_it(tmp_path, body):
    broken = _script(tmp_path / "broken", body)
    with pytest.raises(EngineError) as caught:
        Engine(broken)
    assert str(broken) in str(caught.value) and "\n" not in str(caught.value)


def test_an_engine_that_dies_mid_game_is_one_line(stockfish_path):
    engine = Engine(stockfish_path)
    try:
        os.kill(engine._engine.protocol.transport.get_pid(), signal.SIGKILL)
        with pytest.raises(EngineError, match="failed mid-game") as caught:
            engine.evaluate(chess.Board(), depth=5)
        assert "\n" not in str(caught.value)
    finally:
        engine.close()
        engine.close()  # a second close is harmless
    with pytest.raises(EngineError, match="was closed"):
        engine.best_move(chess.Board(), depth=1)


def test_without_a_limit_the_search_goes_to_the_papers_depth(stockfish):
    board = chess.Board(WHITE_MATES_IN_ONE)  # a tiny tree: depth 20 in a fraction of a second
    _, searched = stockfish.best_move(board)
    assert searched.depth == config.ENGINE_DEPTH == 20  # SPEC: depth 20 for the robot's move
    evaluated = stockfish.evaluate(board)
    assert evaluated.depth == config.EVALUATION_DEPTH < config.ENGINE_DEPTH
