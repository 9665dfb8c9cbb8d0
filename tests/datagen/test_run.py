"""Making a data set (twin.datagen.run): workers, resume after a kill, damaged shards remade
with the same bytes, nothing to resume, the plan before the work."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from twin.datagen import run, shards
from twin.datagen.errors import DatasetDirError
from twin.datagen.manifest import MANIFEST, read_manifest
from twin.datagen.reader import SyntheticDataset
from twin.datagen.run import generate
from twin.files import sha256_file

from datagen_sets import SMALL, assert_same as _assert_same, rows as _rows

pytestmark = pytest.mark.slow


def test_same_data_whatever_the_number_of_workers(small_set, tmp_path):
    # small_set was made by one worker process (the session fixture)
    two = generate(tmp_path / "two", SMALL, workers=2, progress=False)
    assert two.made == 4
    _assert_same(_rows(small_set), _rows(tmp_path / "two"))
    for name in (shards.shard_name(0), shards.shard_name(1)):
        assert (small_set / name).read_bytes() == (tmp_path / "two" / name).read_bytes()
    with SyntheticDataset(small_set) as ds:
        sample = ds[0]
        depth = sample.depth()
        assert depth.shape == (180, 320)
        u, v = np.round(sample.grid_px[4, 4]).astype(int)  # the board centre, 0.5-0.7 m away
        camera_z = (sample.T_world_cam[:3, :3].T @ (np.append(sample.board_pose[:2],
                    sample.board_pose[3]) - sample.T_world_cam[:3, 3]))[2]
        assert abs(depth[v, u] - camera_z) < 0.08  # a piece may stand there


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "twin.cli", "datagen", *args]


def test_resume_after_a_kill(labelled, tmp_path):
    folder = tmp_path / "killed"
    args = ["--positions", "6", "--seed", "11", "--width", "960", "--height", "540",
            "--shard-size", "2", "--workers", "1", "--out", str(folder), "--no-progress"]
    proc = subprocess.Popen(_cli(*args), start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    first = folder / shards.shard_name(0)
    deadline = time.monotonic() + 180
    while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # the run and its worker, mid-way
    proc.wait()
    written = sorted(p.name for p in folder.glob("shard_*.h5"))
    assert first.name in written and len(written) < 3, written
    done = subprocess.run(_cli("--resume", "--out", str(folder), "--no-progress"),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert not [p for p in folder.iterdir() if shards.is_temp(p.name)]
    rows = _rows(folder)
    assert [int(r["index"]) for r in rows] == list(range(6))  # no gap, no duplicate
    _assert_same(rows, _rows(labelled))  # and the same as a run never killed
    assert json.loads((folder / "manifest.json").read_text())["complete"]

    manifest = read_manifest(folder)
    assert all(s["sha256"] == sha256_file(folder / s["file"]) for s in manifest.shards())


def test_resume_remakes_a_damaged_shard_with_the_same_bytes(small_set, tmp_path):
    folder = tmp_path / "set"
    shutil.copytree(small_set, folder)
    damaged = folder / shards.shard_name(1)
    original = damaged.read_bytes()
    data = bytearray(original)
    data[len(data) // 3] ^= 0x10
    damaged.write_bytes(bytes(data))
    untouched = (folder / shards.shard_name(0)).stat().st_mtime_ns
    lines = []
    report = generate(folder, None, workers=0, resume=True, progress=False, notify=lines.append)
    assert report.remade == [shards.shard_name(1)] and report.made == 2 and report.shards == 1
    assert damaged.read_bytes() == original
    assert (folder / shards.shard_name(0)).stat().st_mtime_ns == untouched
    assert any("shard_00001.h5 is damaged" in line for line in lines), lines
    assert read_manifest(folder).complete


def test_resume_records_the_shards_of_an_older_manifest(small_set, tmp_path):
    folder = tmp_path / "old"
    shutil.copytree(small_set, folder)
    values = json.loads((folder / MANIFEST).read_text())
    values["shards"] = [{k: s[k] for k in ("file", "start", "stop")} for s in values["shards"]]
    (folder / MANIFEST).write_text(json.dumps(values))
    assert read_manifest(folder).records == {}
    report = generate(folder, None, workers=0, resume=True, progress=False)
    assert report.made == 0 and report.remade == []
    records = read_manifest(folder).records
    assert {name: r["sha256"] for name, r in records.items()} == \
        {name: sha256_file(small_set / name) for name in (shards.shard_name(0), shards.shard_name(1))}


def test_nothing_to_resume(tmp_path):
    with pytest.raises(DatasetDirError, match="nothing to resume: .*missing does not exist"):
        generate(tmp_path / "missing", SMALL, resume=True, progress=False)
    assert not (tmp_path / "missing").exists()
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "a.txt").write_text("keep")
    with pytest.raises(DatasetDirError, match="nothing to resume: .*holds no manifest.json"):
        generate(tmp_path / "notes", None, resume=True, progress=False)
    assert os.listdir(tmp_path / "notes") == ["a.txt"]


def test_the_plan_is_told_before_any_rendering(tmp_path, monkeypatch):
    lines, seen = [], []

    def no_rendering(folder, manifest, todo, bar, on_done):
        seen.extend(lines)
        assert todo == [0, 1]
        return []

    monkeypatch.setattr(run, "_run_in_process", no_rendering)
    report = generate(tmp_path / "plan", SMALL, workers=0, progress=False, notify=lines.append)
    assert report.made == 0 and len(seen) == 1
    assert seen[0] == (f"datagen: 4 positions at 320 x 180 (jpeg) in 2 shards of up to 2, in this "
                       f"process, into {tmp_path / 'plan'}")
    assert "on 2 worker processes" in run.plan_text(tmp_path, SMALL, 8)
    assert not read_manifest(tmp_path / "plan").complete


def test_llvmpipe_threads_share_the_cores_unless_the_user_sets_them(monkeypatch):
    from twin.datagen.run import llvmpipe_threads

    monkeypatch.delenv("LP_NUM_THREADS", raising=False)
    monkeypatch.setattr("os.cpu_count", lambda: 8)
    assert llvmpipe_threads(2) == 4 and llvmpipe_threads(16) == 1
    monkeypatch.setenv("LP_NUM_THREADS", "0")
    assert llvmpipe_threads(2) == 0
    monkeypatch.setenv("LP_NUM_THREADS", "junk")
    assert llvmpipe_threads(2) == 4
