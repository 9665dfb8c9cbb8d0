"""Tests of the ``twin move`` and ``twin grasp-bench`` command lines (twin.closedloop.commands),
and of ``twin gesture`` (twin.robot.commands), which shares their option helpers."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import chess
import pytest

from twin.cli import EXIT_ERROR, build_parser, main
from twin.robot.grasp_check import GraspOutcome
from twin.robot.move import MoveReport, StepReport

TWO_KINGS = "4k3/8/8/8/8/8/8/K3K3 w - - 0 1"
WRONG_SIDE_IN_CHECK = "4k3/8/8/8/8/8/4r3/4K3 b - - 0 1"
PAWN_ON_BACK_RANK = "P3k3/8/8/8/8/8/8/4K3 w - - 0 1"


@pytest.mark.slow
def test_move_prints_a_json_report(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["move", "--move", "e2e4", "--speed", "1", "--belief", "truth", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["success"] and report["code"] == "e2e400000" and report["belief"] == "truth"
    assert report["steps"][0]["grasp"]["success"]
    assert report["verification"]["displaced_mm"] == {}
    assert 1.0 < report["duration_s"] < 10.0
    after = chess.Board()
    after.push_uci("e2e4")
    assert report["fen_after"] == after.fen()
    grasp = report["steps"][0]["grasp"]
    lo, hi = grasp["expected_finger_gap_mm"]
    assert lo <= grasp["finger_gap_mm"] <= hi and "opening_mm" not in grasp


@pytest.mark.parametrize("argv, message", [
    (["move", "--move", "e2e5"], "not legal"),
    (["move", "--move", "xx"], "not a UCI move"),
    (["move", "--move", "e2e4", "--speed", "2"], "--speed"),
    (["move", "--fen", "not a fen", "--move", "e2e4"], "invalid FEN"),
    (["gesture", "wave"], "unknown gesture"),
])
def test_user_errors_are_one_line(argv: list[str], message: str,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert main(argv) == EXIT_ERROR
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


@pytest.fixture
def no_scene(monkeypatch: pytest.MonkeyPatch):
    """Fail the test if a command gets as far as building a scene."""
    import twin.scenes.builder

    def build_scene(*args, **kwargs):
        raise AssertionError("a scene was built: the error came after the work started")

    monkeypatch.setattr(twin.scenes.builder, "build_scene", build_scene)


@pytest.mark.parametrize("argv, words", [
    (["move", "--fen", TWO_KINGS, "--move", "a1a2"], "White has 2 kings"),
    (["move", "--fen", WRONG_SIDE_IN_CHECK, "--move", "e8d8"], "OPPOSITE_CHECK"),
    (["move", "--fen", PAWN_ON_BACK_RANK, "--move", "e1e2"], "PAWNS_ON_BACKRANK"),
    (["move", "--move", "e2e4", "--speed", "fast"], "--speed"),
    (["move", "--move", "e2e4", "--speed", "nan"], "--speed"),
    (["move", "--move", "e2e4", "--video-size", "320x180"], "needs --video"),
    (["move", "--move", "e2e4", "--video", "{d}/m.mp4", "--video-size", "320"], "WIDTHxHEIGHT"),
    (["move", "--move", "e2e4", "--video", "{d}/m.mp4", "--video-size", "321x180"], "even"),
    (["move", "--move", "e2e4", "--video", "{d}/m.mp4", "--video-size", "99998x180"],
     "renderer"),
    (["move", "--move", "e2e4", "--video", "{d}"], "directory"),
    (["move", "--move", "e2e4", "--video", "{d}/kept.txt/m.mp4"], "not a directory"),
    (["move", "--move", "e2e4", "--video", "{d}/m.gif"], ".mp4"),
    (["move", "--move", "e2e4", "--video", "/proc/twin_test/m.mp4"], "cannot write"),
    (["move", "--move", "e2e4", "--json", "--bogus"], "unrecognized"),
    (["gesture", "nod", "--fen", "not a fen"], "invalid FEN"),
    (["gesture", "nod", "--speed", "0"], "--speed"),
    (["gesture", "nod", "--video", "{d}/g.mp4", "--video-size", "big"], "WIDTHxHEIGHT"),
    (["gesture", "nod", "--video", "{d}"], "directory"),
])
def test_bad_options_are_one_line_before_any_work(argv: list[str], words: str, tmp_path: Path,
                                                  no_scene, capsys) -> None:
    (tmp_path / "kept.txt").write_text("kept\n")
    status = main([a.format(d=tmp_path) for a in argv])
    err = capsys.readouterr().err
    assert status == EXIT_ERROR, err
    assert err.startswith("twin: error: ") and err.count("\n") == 1 and words in err, err
    assert [p.name for p in tmp_path.iterdir()] == ["kept.txt"]  # nothing left, nothing lost
    assert (tmp_path / "kept.txt").read_text() == "kept\n"


def test_the_checks_come_before_the_simulator_is_loaded() -> None:
    code = ("import sys; from twin.cli import main; "
            f"rc = main(['move', '--fen', {TWO_KINGS!r}, '--move', 'a1a2']); "
            "print(rc, 'mujoco' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.split() == [str(EXIT_ERROR), "False"], out.stderr


def test_missing_video_support_is_a_clear_error(monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str],
                                                tmp_path, no_scene) -> None:
    import builtins

    real_import = builtins.__import__

    def no_ffmpeg(name, *args, **kwargs):
        if name == "imageio_ffmpeg":
            raise ImportError(name=name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ffmpeg)
    assert main(["move", "--move", "e2e4", "--video", str(tmp_path / "m.mp4")]) == EXIT_ERROR
    assert "imageio-ffmpeg" in capsys.readouterr().err


@pytest.fixture
def fake_move(monkeypatch: pytest.MonkeyPatch):
    """Run ``twin move`` without physics: a fixed report, no scene, a recorder that records."""
    import twin.robot.move
    import twin.robot.runner
    import twin.robot.video
    import twin.scenes.builder

    seen: dict = {}
    grasp = GraspOutcome("Ng1", True, 0.00349, 0.0015, 0.0057, True, True)

    def execute_move(runner, board, move, world=None):
        seen["move"] = move.uci()
        seen["world"] = world
        after = board.copy()
        after.push(move)
        return MoveReport(board.fen(), move.uci(), "g1f310000", "hop", success=True,
                          duration=6.4, speed=runner.speed,
                          steps=[StepReport("hop N g1->f3", "hop", "Ng1", 4.9, grasp)],
                          fen_after=after.fen())

    class Recorder:
        fps = 25

        def __init__(self, scene, path, size):
            seen["size"] = size

        def capture(self, *_):
            pass

        def close(self):
            seen["closed"] = True

    def build_scene(cfg):
        seen["config"] = cfg
        return SimpleNamespace(config=cfg)

    def runner(scene, speed):
        return SimpleNamespace(scene=scene, speed=speed,
                               executor=SimpleNamespace(set_frame_callback=lambda *a: None))

    monkeypatch.setattr(twin.robot.move, "execute_move", execute_move)
    monkeypatch.setattr(twin.robot.runner, "MotionRunner", runner)
    monkeypatch.setattr(twin.scenes.builder, "build_scene", build_scene)
    monkeypatch.setattr(twin.robot.video, "VideoRecorder", Recorder)
    return seen


def test_one_name_for_the_finger_gap_and_the_position_after(fake_move, capsys) -> None:
    assert main(["move", "--move", "g1f3", "--belief", "truth"]) == 0
    text = capsys.readouterr().out
    assert "finger gap 7.0 mm" in text and "opening" not in text
    after = chess.Board()
    after.push_uci("g1f3")
    assert f"position after: {after.fen()}" in text
    assert main(["move", "--move", "g1f3", "--belief", "truth", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["steps"][0]["grasp"]["finger_gap_mm"] == 6.98  # the same 7.0 mm, in the JSON
    assert data["fen_after"] == after.fen() and data["speed"] == 0.6


def test_the_video_size_reaches_the_recorder(fake_move, tmp_path: Path, capsys) -> None:
    from twin.scenes.builder import DEFAULT_OFFSCREEN

    clip = str(tmp_path / "m.mp4")
    assert main(["move", "--move", "g1f3", "--belief", "truth", "--video", clip]) == 0
    assert fake_move["size"] == (640, 360) and fake_move["closed"]
    assert fake_move["config"].offscreen == DEFAULT_OFFSCREEN
    assert main(["move", "--move", "g1f3", "--belief", "truth", "--video", clip,
                 "--video-size", "320x180"]) == 0
    assert fake_move["size"] == (320, 180)
    wide = (DEFAULT_OFFSCREEN[0] + 64, 200)  # wider than the scene renders by default
    assert main(["move", "--move", "g1f3", "--belief", "truth", "--video", clip,
                 "--video-size", f"{wide[0]}x{wide[1]}"]) == 0
    assert fake_move["config"].offscreen == (wide[0], DEFAULT_OFFSCREEN[1])
    assert f"video: {clip}" in capsys.readouterr().out


def test_the_help_tells_the_cost_and_the_options() -> None:
    parser = build_parser()
    subparsers = parser._subparsers._group_actions[0].choices
    for name in ("move", "gesture"):
        text = " ".join(subparsers[name].format_help().split())
        assert "--video-size WxH" in text and "640x360" in text
        assert "several times the simulation's own time" in text and "about 7x" in text
    assert "a game can reach" in " ".join(subparsers["move"].format_help().split())


@pytest.mark.slow
def test_gesture_command(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["gesture", "look", "--speed", "1"]) == 0
    assert capsys.readouterr().out.startswith("look ok")


@pytest.mark.slow
def test_move_plans_from_the_localized_belief_by_default(capsys) -> None:
    assert main(["move", "--move", "e2e4", "--speed", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["belief"] == "localized" and report["success"], report["error"]


@pytest.mark.slow
def test_grasp_bench_prints_every_trial_and_the_rate_per_condition(tmp_path, capsys) -> None:
    out = tmp_path / "gb"
    argv = ["grasp-bench", "--pieces", "king", "--squares", "h8", "--shifts", "centre,4",
            "--directions", "up", "--trials", "1", "--belief", "truth", "--error-model", "zero",
            "--out", str(out), "--json"]
    assert main(argv) == 0
    summary = json.loads(capsys.readouterr().out)
    assert [(t["piece"], t["square"], t["shift"], t["direction"]) for t in summary["trials"]] == \
        [("king", "h8", "centre", "-"), ("king", "h8", 4.0, "up")]
    assert {"correct", "failure"} <= set(summary["trials"][0])
    assert {c["key"]: c["rate"] for c in summary["conditions"]} == \
        {"king_h8_centre": 1.0, "king_h8_4mm_up": 1.0}
    assert sorted(p.name for p in out.iterdir()) == [
        "chart.png", "heatmap.png", "settings.json", "summary.json", "table.md", "trials.jsonl"]
    assert main(argv) == EXIT_ERROR  # the folder holds a run: --resume or another --out
    assert "--resume" in capsys.readouterr().err
    assert main(argv + ["--resume"]) == 0
    assert len(json.loads(capsys.readouterr().out)["trials"]) == 2
