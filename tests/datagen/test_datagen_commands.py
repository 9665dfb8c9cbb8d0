"""``twin datagen`` (twin.datagen.commands): bad input in one line, inspect and --verify,
--resume with nothing to resume, damaged shards, unwritable outputs, the plan, a closed pipe."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from twin.cli import main
from twin.datagen import run, shards
from twin.datagen.manifest import MANIFEST

pytestmark = pytest.mark.slow


def _flip(path: Path) -> None:
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))


def _fail(capsys, *args) -> str:
    assert main(["datagen", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("twin: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


def test_bad_input_is_reported_and_loses_nothing(labelled, tmp_path, capsys):
    def run(*args) -> str:
        assert main(["datagen", *args]) == 2
        err = capsys.readouterr().err
        assert err.startswith("twin: error: ") and err.count("\n") == 1, err
        return err

    out = str(tmp_path / "new")
    assert "not found" in run("--pgn", str(tmp_path / "missing.pgn"), "--positions", "2", "--out", out)
    garbage = tmp_path / "garbage.pgn"
    garbage.write_text("not a game\n")
    assert "no game" in run("--pgn", str(garbage), "--positions", "2", "--out", out)
    short = tmp_path / "short.pgn"
    short.write_text('[Event "x"]\n\n1. e4 e5 2. Nf3 *\n')
    assert "only 4" in run("--pgn", str(short), "--positions", "10", "--out", out)
    assert not Path(out).exists()
    assert "must be positive" in run("--positions", "0", "--out", out)
    assert "must be positive" in run("--width", "0", "--out", out)
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    assert "not empty" in run("--positions", "2", "--out", str(other))
    assert (other / "notes.txt").read_text() == "keep me"
    before = {p.name: p.stat().st_mtime_ns for p in labelled.iterdir()}
    assert "already holds a complete data set" in run("--positions", "6", "--out", str(labelled))
    assert "other settings" in run("--resume", "--seed", "12", "--out", str(labelled))
    assert {p.name: p.stat().st_mtime_ns for p in labelled.iterdir()} == before
    assert "no manifest" in run("inspect", str(other))


def test_inspect(labelled, capsys):
    assert main(["datagen", "inspect", str(labelled), "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["stored"] == 6 and stats["complete"] and stats["shards"] == [3, 3]
    assert sum(stats["classes"]["all"].values()) == 6 * 64
    assert main(["datagen", "inspect", str(labelled)]) == 0
    assert "squares per class" in capsys.readouterr().out
    assert stats["integrity"] == {"checked": "size and samples", "shards": 3, "unverifiable": []}
    assert main(["datagen", "inspect", str(labelled), "--verify", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["integrity"]["checked"] == "sha256"


def test_resume_with_nothing_to_resume_makes_nothing(tmp_path, capsys):
    missing = tmp_path / "missing"
    err = _fail(capsys, "--out", str(missing), "--resume", "--no-progress")
    assert "nothing to resume" in err and str(missing) in err
    assert not missing.exists()
    (tmp_path / "empty").mkdir()
    assert "holds no manifest.json" in _fail(capsys, "--out", str(tmp_path / "empty"), "--resume")
    assert os.listdir(tmp_path / "empty") == []


def test_damaged_shards_are_one_line_each_tool(small_set, tmp_path, capsys):
    folder = tmp_path / "set"
    shutil.copytree(small_set, folder)
    assert main(["datagen", "inspect", str(folder), "--verify"]) == 0
    assert "integrity: 2 shards match" in capsys.readouterr().out
    _flip(folder / shards.shard_name(1))
    assert main(["datagen", "inspect", str(folder)]) == 0  # same size and rows: not seen
    capsys.readouterr()
    err = _fail(capsys, "inspect", str(folder), "--verify")
    assert f"damaged shard {folder / shards.shard_name(1)}" in err and "SHA-256" in err
    png = tmp_path / "p.png"
    err = _fail(capsys, "preview", str(folder), "--index", "3", "--out", str(png))
    assert "shard_00001.h5" in err and not png.exists()
    assert "shard_00001.h5" in _fail(capsys, "export", str(folder), "--out", str(tmp_path / "x"))
    truncated = folder / shards.shard_name(0)
    truncated.write_bytes(truncated.read_bytes()[:500])
    err = _fail(capsys, "inspect", str(folder))
    assert "shard_00000.h5: it is 500 bytes" in err and "more damaged" not in err
    err = _fail(capsys, "inspect", str(folder), "--verify")  # the flipped one too
    assert "shard_00000.h5: it is 500 bytes" in err and "(and 1 more damaged shard)" in err


def test_an_older_manifest_is_read_and_said_unverifiable(small_set, tmp_path, capsys):
    folder = tmp_path / "old"
    shutil.copytree(small_set, folder)
    values = json.loads((folder / MANIFEST).read_text())
    values["shards"] = [{k: s[k] for k in ("file", "start", "stop")} for s in values["shards"]]
    (folder / MANIFEST).write_text(json.dumps(values))
    assert main(["datagen", "inspect", str(folder), "--verify"]) == 0
    out = capsys.readouterr().out
    assert "2 shards have no recorded SHA-256" in out and "cannot be verified" in out


def test_outputs_are_checked_writable_before_any_work(labelled, tmp_path, capsys, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    monkeypatch.setattr(run, "generate", lambda *a, **k: pytest.fail("work started"))
    assert "not a writable directory" in _fail(capsys, "--positions", "2", "--out",
                                                str(blocker / "set"))
    assert "exists and is not a folder" in _fail(capsys, "--positions", "2", "--out", str(blocker))
    err = _fail(capsys, "preview", str(labelled), "--index", "0", "--out", str(blocker / "p.png"))
    assert "not a writable directory" in err
    assert "is a directory" in _fail(capsys, "preview", str(labelled), "--index", "0",
                                      "--out", str(tmp_path))
    assert "not a writable directory" in _fail(capsys, "export", str(labelled), "--out",
                                                str(blocker / "x"))
    assert "not an empty folder" in _fail(capsys, "export", str(labelled), "--out", str(labelled))
    assert blocker.read_text() == "not a folder"


def test_the_plan_comes_first_and_help_says_the_default_job(tmp_path, capsys, monkeypatch):
    def no_rendering(folder, manifest, todo, bar, on_done):
        assert "datagen: 2 positions at 1920 x 1080" in capsys.readouterr().err
        return []

    monkeypatch.setattr(run, "_run_in_process", no_rendering)
    assert main(["datagen", "--positions", "2", "--workers", "0", "--out", str(tmp_path / "s"),
                 "--no-progress"]) == 0
    assert "this run made 0" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main(["datagen", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "5,000 positions at 1920 x 1080 on all cores" in text
    assert "need not be reachable in a game" in text


def test_a_closed_pipe_is_no_traceback(labelled):
    read, write = os.pipe()
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    proc = subprocess.Popen([sys.executable, "-m", "twin.cli", "datagen", "inspect",
                             str(labelled)], stdout=write, stderr=subprocess.PIPE, env=env)
    os.close(write)
    os.close(read)  # the reader is gone before the command prints (like `| head` done)
    _, err = proc.communicate(timeout=120)
    assert "Traceback" not in err.decode() and "BrokenPipe" not in err.decode(), err
    assert proc.returncode == 0
