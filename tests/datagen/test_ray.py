"""Shards as Ray tasks (twin.datagen.ray_backend, ``twin datagen --ray``): a local Ray with 2
CPUs makes the bytes of a local run, resumes like one, makes a job array's part; no Ray, or a
bad address, is one line. One Ray instance serves the module (its start takes 5-20 s here) and
leaves no process behind."""

from __future__ import annotations

import json
import os
import shutil
import socket
import sys
import tempfile
import time
from pathlib import Path

import pytest

from twin.cli import main
from twin.datagen.manifest import MANIFEST
from twin.datagen.run import generate
from twin.datagen.shards import shard_name

from datagen_sets import TINY, error_line, manifest_without_runs, shard_bytes

ray = pytest.importorskip("ray")
pytestmark = pytest.mark.slow

def _children() -> dict[int, list[int]]:
    tree: dict[int, list[int]] = {}
    for entry in filter(str.isdigit, os.listdir("/proc")):
        try:  # after the parenthesized command name: the state, then the parent's pid
            stat = Path(f"/proc/{entry}/stat").read_text().rpartition(")")[2].split()
        except OSError:
            continue  # gone meanwhile
        tree.setdefault(int(stat[1]), []).append(int(entry))
    return tree


def _descendants(pid: int) -> set[int]:
    tree, found, todo = _children(), set(), [pid]
    while todo:
        for child in tree.get(todo.pop(), []):
            found.add(child)
            todo.append(child)
    return found


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0] != "Z"
    except OSError:
        return False


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray with 2 CPUs, its files under /tmp (short: Ray's socket paths must fit)."""
    temp = tempfile.mkdtemp(prefix="ray-", dir="/tmp")
    # children the suite had before (multiprocessing's resource tracker of earlier tests) stay
    before = _descendants(os.getpid())
    ray.init(num_cpus=2, include_dashboard=False, _temp_dir=temp, log_to_driver=False)
    yield
    started = _descendants(os.getpid()) - before  # Ray's servers and workers, before they go
    ray.shutdown()
    deadline = time.monotonic() + 30
    while any(_running(p) for p in started) and time.monotonic() < deadline:
        time.sleep(0.2)
    shutil.rmtree(temp, ignore_errors=True)
    assert not [p for p in started if _running(p)], "Ray processes left running"


@pytest.fixture(scope="module")
def on_ray(local_ray, tmp_path_factory) -> Path:
    """TINY made as Ray tasks (only read)."""
    folder = tmp_path_factory.mktemp("ray") / "on_ray"
    report = generate(folder, TINY, workers=2, ray="", progress=False)
    assert (report.made, report.shards) == (5, 3)
    return folder


def test_a_local_ray_makes_the_bytes_of_a_local_run(tiny_set, on_ray):
    assert shard_bytes(on_ray) == shard_bytes(tiny_set)
    assert len(shard_bytes(tiny_set)) == 3
    assert manifest_without_runs(on_ray) == manifest_without_runs(tiny_set)
    run = json.loads((on_ray / MANIFEST).read_text())["runs"][-1]
    assert run["ray"] == "local" and run["made"] == 5
    assert not [p for p in on_ray.iterdir() if p.name.startswith(".")]


def test_a_ray_run_resumes_and_makes_a_part(tiny_set, on_ray, tmp_path, capsys):
    folder = tmp_path / "killed"
    shutil.copytree(on_ray, folder)
    (folder / shard_name(1)).unlink()  # never written
    (folder / f".{shard_name(1)}.tmp-99999").write_bytes(b"half")  # a task killed mid-write
    data = bytearray((folder / shard_name(2)).read_bytes())
    data[len(data) // 2] ^= 0xFF  # damaged on disk
    (folder / shard_name(2)).write_bytes(bytes(data))
    assert main(["datagen", "--resume", "--out", str(folder), "--workers", "2", "--no-progress",
                 "--ray"]) == 0
    err = capsys.readouterr().err
    assert "as Ray tasks on a local Ray" in err and f"{shard_name(2)} is damaged" in err
    assert shard_bytes(folder) == shard_bytes(tiny_set)
    assert sorted(p.name for p in folder.iterdir()) == sorted(p.name for p in tiny_set.iterdir())
    assert json.loads((folder / MANIFEST).read_text())["complete"]

    part = tmp_path / "part"
    assert main(["datagen", "--positions", "5", "--seed", "3", "--width", "160", "--height", "90",
                 "--shard-size", "2", "--shard", "1/2", "--out", str(part), "--no-progress",
                 "--ray"]) == 0
    assert shard_bytes(part) == {shard_name(1): (tiny_set / shard_name(1)).read_bytes()}
    assert json.loads((part / "part_1_of_2.json").read_text())["complete"]


def test_no_ray_or_a_bad_address_is_one_line(tmp_path, capsys, monkeypatch):
    out = tmp_path / "new"
    args = ["datagen", "--positions", "2", "--width", "160", "--height", "90", "--out", str(out)]
    assert main([*args, "--ray", "generate"]) == 2
    assert "'generate' is not a Ray address" in error_line(capsys)
    assert main([*args, "--workers", "0", "--ray"]) == 2
    assert "--workers" in error_line(capsys)
    with socket.socket() as sock:  # a port nothing listens on: refused in seconds, not minutes
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    assert main([*args, f"--ray=127.0.0.1:{port}"]) == 2
    assert f"nothing answers at 127.0.0.1:{port}" in error_line(capsys)
    monkeypatch.setitem(sys.modules, "ray", None)  # as if the extra were not installed
    assert main([*args, "--ray"]) == 2
    assert "pip install 'chess-twin[scale]'" in error_line(capsys)
    assert not out.exists()
