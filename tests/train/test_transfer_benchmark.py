"""Tests of benchmarks/transfer.py on a user's folder of labelled photos (``--real``)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("bench_transfer", ROOT / "benchmarks" / "transfer.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


def test_a_folder_of_photos_is_read_zero_shot_and_after_few_shot(photos, tmp_path):
    out = tmp_path / "transfer.json"
    argv = ["--real", str(photos), "--shots", "1", "--epochs", "0+1", "--work",
            str(tmp_path / "work"), "--out", str(out)]
    assert bench.main(argv) == 0
    result = json.loads(out.read_text())
    assert result["source"] == "real" and result["shots"] == 1
    assert len(result["train"]) == 1 and len(result["held_out"]) == 2
    assert not set(result["train"]) & set(result["held_out"])
    for key in ("zero_shot_squares", "few_shot_squares"):
        assert 0.0 <= result[key] <= 1.0
    assert result["zero_shot_squares"] == result["before"]["read"]["valid"]["squares"]


def test_too_many_shots_or_no_folder_is_one_line_and_writes_nothing(photos, tmp_path, capsys):
    out = tmp_path / "transfer.json"
    assert bench.main(["--real", str(photos), "--shots", "3", "--out", str(out)]) == 2
    assert bench.main(["--real", str(tmp_path / "none"), "--out", str(out)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 2 and "--shots must be" in lines[0] and "no such folder" in lines[1]
    assert not out.exists()
