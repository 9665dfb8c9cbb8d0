"""Tests of twin.machine: what a benchmark records about the machine."""

import json
import os
import platform
import sys

from twin.machine import machine_info


def test_machine_info_reports_this_machine_as_json(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "egl")
    info = machine_info()
    assert set(info) == {"platform", "python", "cpu", "cpu_count", "load_average_1m", "MUJOCO_GL"}
    assert json.loads(json.dumps(info)) == info
    assert info["python"] == platform.python_version() == sys.version.split()[0]
    assert info["cpu_count"] == os.cpu_count()
    assert info["MUJOCO_GL"] == "egl"
    assert info["platform"] == platform.platform()
    assert isinstance(info["cpu"], str)
    load = info["load_average_1m"]
    assert load is None or (load >= 0 and round(load, 2) == load)


def test_an_unset_gl_back_end_is_reported_as_none(monkeypatch):
    monkeypatch.delenv("MUJOCO_GL", raising=False)
    assert machine_info()["MUJOCO_GL"] is None


def test_the_commit_is_this_checkout_s_or_none_outside_one(tmp_path):
    import subprocess

    from twin.machine import commit

    here = commit()
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], text=True,
                          capture_output=True).stdout.strip()
    assert here is not None and here.split("+")[0] == head
    assert commit(tmp_path) is None
