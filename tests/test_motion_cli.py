"""Tests of the ``twin move`` and ``twin gesture`` commands."""

from __future__ import annotations

import json

import pytest

from twin.cli import EXIT_ERROR, main

pytestmark = pytest.mark.slow


def test_move_prints_a_json_report(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["move", "--move", "e2e4", "--speed", "1", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["success"] and report["code"] == "e2e400000"
    assert report["steps"][0]["grasp"]["success"]
    assert report["verification"]["displaced_mm"] == {}
    assert 1.0 < report["duration_s"] < 10.0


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


def test_gesture_command(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["gesture", "look", "--speed", "1"]) == 0
    assert capsys.readouterr().out.startswith("look ok")


def test_missing_video_support_is_a_clear_error(monkeypatch: pytest.MonkeyPatch,
                                                capsys: pytest.CaptureFixture[str],
                                                tmp_path) -> None:
    import builtins

    real_import = builtins.__import__

    def no_ffmpeg(name, *args, **kwargs):
        if name == "imageio_ffmpeg":
            raise ImportError(name=name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ffmpeg)
    assert main(["move", "--move", "e2e4", "--video", str(tmp_path / "m.mp4")]) == EXIT_ERROR
    assert "imageio-ffmpeg" in capsys.readouterr().err
