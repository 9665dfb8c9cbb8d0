"""Tests of ``twin play``: the contract's defaults, resume after a kill, a folder holding a game."""

import json
import os
import signal
import subprocess
import sys
import time

import chess.pgn
import pytest

from twin.cli import EXIT_ERROR, main


@pytest.fixture(scope="module", autouse=True)
def _stockfish(stockfish_path):
    """Every test here plays with Stockfish (tests/game/conftest.py)."""


def _moves(path):
    with open(path) as fh:
        return [m.uci() for m in chess.pgn.read_game(fh).mainline_moves()]


def _log(out):
    return [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]


@pytest.mark.slow
def test_the_contract_runs_with_every_other_option_at_its_default(tmp_path, capsys):
    # The contract's command, one ply instead of six (the robot's localized, depth-20 move).
    out = tmp_path / "game"
    assert main(["play", "--perception", "oracle", "--plies", "1", "--seed", "2",
                 "--out", str(out)]) == 0
    (record,) = _log(out)
    assert record["side_kind"] == "robot" and record["side"] == "white"
    assert record["evaluation"]["depth"] >= 20 and record["verified"]
    assert _moves(out / "game.pgn") == [record["move"]["uci"]]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["perception"] == "oracle" and summary["plies"] == 1
    assert json.loads((out / "game.json").read_text())["belief"] == "localized"
    assert "1 plies" in capsys.readouterr().out


@pytest.mark.slow
def test_a_killed_game_resumes_from_its_last_completed_ply(tmp_path):
    out = tmp_path / "game"
    argv = ["play", "--white", "human", "--black", "robot", "--depth", "1", "--belief", "truth",
            "--perception", "oracle",
            "--plies", "2", "--seed", "7", "--out", str(out)]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "twin.cli", *argv], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            log = out / "log.jsonl"
            if log.exists() and log.read_text().count("\n") >= 1:
                break
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)  # during the robot's ply 2
    finally:
        proc.wait()
    first = _log(out)
    assert len(first) == 1, proc.stderr.read()  # (its PGN may lag: the kill can fall between)
    with open(out / "log.jsonl", "a") as fh:
        fh.write('{"ply": 2, "torn')  # a kill mid-write leaves half a line
    assert main([*argv, "--resume"]) == 0
    log = _log(out)
    assert [r["ply"] for r in log] == [1, 2] and log[0] == first[0]
    assert log[1]["side_kind"] == "robot" and log[1]["fen_before"] == first[0]["fen_after"]
    assert _moves(out / "game.pgn") == [first[0]["move"]["uci"], log[1]["move"]["uci"]]


def test_a_folder_holding_another_game_is_one_line_without_resume(tmp_path, capsys):
    out = tmp_path / "game"
    out.mkdir()
    saved = json.dumps({"fen": "startpos", "white": "robot", "black": "human", "seed": 1,
                        "perception": "oracle", "replay": None, "game": None})
    (out / "game.json").write_text(saved)
    assert main(["play", "--out", str(out)]) == EXIT_ERROR
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "holds a game already" in err[0]
    assert (out / "game.json").read_text() == saved
    assert main(["play", "--seed", "2", "--resume", "--out", str(out)]) == EXIT_ERROR
    assert "seed=1" in capsys.readouterr().err
