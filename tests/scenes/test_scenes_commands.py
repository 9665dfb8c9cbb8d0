"""Tests of twin.scenes.commands: ``twin render`` and ``twin scene`` check their arguments first.

(Named with its package: several packages have a commands module.) The writing of a PNG and an
MJCF folder is tested in tests/test_cli.py.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from twin.cli import EXIT_BROKEN_PIPE, EXIT_ERROR, build_parser, main
from twin.scenes.render import max_image_side

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def no_scene(monkeypatch):
    """Fail the test if a command gets as far as building a scene."""
    from twin.scenes import builder

    def refuse(*args, **kwargs):
        raise AssertionError("the scene was built before the arguments were checked")

    monkeypatch.setattr(builder, "build_scene", refuse)


def _one_line_error(capsys) -> str:
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith("twin: error: ") and captured.err.count("\n") == 1
    return captured.err


@pytest.mark.parametrize("size", [("--width",), ("--height",)])
def test_a_size_above_the_renderers_limit_is_refused_naming_it(size, tmp_path, capsys, no_scene):
    limit = max_image_side()
    out = tmp_path / "x.png"
    assert main(["render", size[0], str(limit + 1), "--out", str(out)]) == EXIT_ERROR
    err = _one_line_error(capsys)
    assert f"at most {limit} px" in err and str(limit + 1) in err
    assert not out.exists()


def test_render_outputs_are_checked_before_the_scene(tmp_path, capsys, no_scene):
    blocker = tmp_path / "file"
    blocker.write_text("kept")
    assert main(["render", "--out", str(tmp_path / "x.png"), "--camera-out",
                 str(blocker / "cam.json"), "--width", "16", "--height", "9"]) == EXIT_ERROR
    assert "not a writable directory" in _one_line_error(capsys)
    assert blocker.read_text() == "kept" and not (tmp_path / "x.png").exists()


@pytest.mark.parametrize("where", ["file", "under_file"])
def test_scene_out_is_checked_before_the_scene(where, tmp_path, capsys, no_scene):
    blocker = tmp_path / "file"
    blocker.write_text("kept")
    out = blocker if where == "file" else blocker / "scene"
    assert main(["scene", "--out", str(out)]) == EXIT_ERROR
    assert "cannot write into" in _one_line_error(capsys)
    assert blocker.read_text() == "kept"


@pytest.mark.parametrize("command", ["render", "scene"])
def test_the_help_says_any_placement_is_drawn(command):
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    text = " ".join(sub.choices[command].format_help().split())
    assert "any placement a FEN describes" in text
    assert "need not be reachable in a game" in text


def test_help_into_a_closed_pipe_prints_no_traceback():
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        done = subprocess.run([sys.executable, "-m", "twin.cli", "render", "--help"],
                              stdout=write_end, stderr=subprocess.PIPE, text=True, cwd=REPO,
                              timeout=120)
    finally:
        os.close(write_end)
    assert "Traceback" not in done.stderr and done.stderr == ""
    assert done.returncode in (0, EXIT_BROKEN_PIPE)
