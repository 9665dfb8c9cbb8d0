"""``benchmarks/architectures.py``: its options, its table, and one tiny cell on toy crops."""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
_SPEC = importlib.util.spec_from_file_location("architectures_benchmark",
                                               ROOT / "benchmarks" / "architectures.py")
bench = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(bench)

#: A real data set, where this machine has one (the end-to-end test skips without it).
REAL_DATA = Path(os.environ.get("TWIN_ARCH_BENCH_DATA", "/work/data/f2k"))


@pytest.fixture()
def data(tmp_path) -> Path:
    """A folder that passes the cheap checks (a manifest; nothing is read from it here)."""
    (tmp_path / "manifest.json").write_text("{}")
    return tmp_path


def test_the_defaults_are_the_issues_grid(data) -> None:
    args = bench.parse_args(["--data", str(data)])
    assert args.task == "piece"
    assert args.archs == ["small_cnn", "mobilenet_v3_small", "resnet18", "resnet34"]
    assert args.sizes == [0.5, 0.64]
    assert (args.budget_s, args.max_train, args.max_val) == (120.0, 300, 60)
    assert (args.batch_size, args.lr, args.threads) == (32, 2e-3, [1])
    assert args.out == bench.RESULTS / "architectures_piece.json"
    args = bench.parse_args(["--data", str(data), "--task", "occupancy", "--threads", "1,2",
                             "--scales", "0.5, 64x64", "--archs", "resnet18"])
    assert args.out.name == "architectures_occupancy.json"
    assert args.threads == [1, 2] and args.sizes == [0.5, (64, 64)] and args.archs == ["resnet18"]


def test_input_sizes_are_scaled_as_twin_train_scales_them() -> None:
    assert bench.cell_input_hw("piece", "small_cnn", 0.5) == (100, 50)
    assert bench.cell_input_hw("piece", "resnet18", 0.64) == (128, 64)
    assert bench.cell_input_hw("occupancy", "mobilenet_v3_small", 0.64) == (64, 64)
    assert bench.cell_input_hw("occupancy", "inception_v3", 0.5) == (75, 75)  # its min side
    assert bench.cell_input_hw("piece", "resnet34", (90, 45)) == (90, 45)


@pytest.mark.parametrize("argv, message", [
    (["--archs", "small_cnn,vgg16"], "unknown architecture 'vgg16'"),
    (["--archs", "small_cnn,small_cnn"], "given twice"),
    (["--archs", "small_cnn,"], "empty item"),
    (["--scales", "0"], "above 0"),
    (["--scales", "nan"], "above 0"),
    (["--scales", "big"], "neither a scale"),
    (["--scales", "100x"], "not HxW"),
    (["--scales", "0x50"], "positive"),
    (["--budget-s", "0"], "--budget-s"),
    (["--budget-s", "soon"], "invalid float"),
    (["--max-val", "0"], "--max-val must be at least 1"),
    (["--batch-size", "1"], "--batch-size must be at least 2"),
    (["--threads", "1,two"], "--threads"),
    (["--threads", "0"], "--threads must be at least 1"),
    (["--task", "kings"], "invalid choice"),
    (["--lr", "-1"], "--lr"),
])
def test_bad_options_are_refused(data, argv, message) -> None:
    with pytest.raises(bench.UsageError, match=message):
        bench.parse_args(["--data", str(data), *argv])


def test_bad_data_and_out_are_refused(tmp_path, data) -> None:
    with pytest.raises(bench.UsageError, match="no such folder"):
        bench.parse_args(["--data", str(tmp_path / "nowhere")])
    (tmp_path / "plain").mkdir()
    with pytest.raises(bench.UsageError, match="no manifest.json"):
        bench.parse_args(["--data", str(tmp_path / "plain")])
    with pytest.raises(bench.UsageError, match="is a folder"):
        bench.parse_args(["--data", str(data), "--out", str(tmp_path)])
    with pytest.raises(bench.UsageError, match="required"):
        bench.parse_args([])


def test_main_reports_a_bad_option_in_one_line_with_status_2(data, capsys) -> None:
    assert bench.main(["--data", str(data), "--archs", "alexnet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("architectures.py: error: unknown architecture")


def test_the_table_has_one_inference_column_per_thread_count() -> None:
    rows = [{"arch": "small_cnn", "input_hw": [100, 50], "params": 838428,
             "train_crops_per_s": 87.54, "infer_crops_per_s_1t": 352.2,
             "infer_crops_per_s_2t": 281.46, "val_accuracy": 0.4516, "crops_seen": 878},
            {"arch": "resnet34", "input_hw": [128, 64], "params": 21290000,
             "train_crops_per_s": float("nan"), "infer_crops_per_s_1t": 20.0,
             "val_accuracy": 0.9, "crops_seen": 12345}]
    lines = bench.format_table(rows, [1, 2]).splitlines()
    assert lines[0] == ("| arch | input HxW | params | train crops/s | infer crops/s (1 thr) | "
                        "infer crops/s (2 thr) | val accuracy | crops seen |")
    assert lines[1] == "|---|---|---:|---:|---:|---:|---:|---:|"
    assert lines[2] == "| small_cnn | 100x50 | 838,428 | 87.5 | 352.2 | 281.5 | 45.16% | 878 |"
    assert lines[3] == "| resnet34 | 128x64 | 21,290,000 | - | 20.0 | - | 90.00% | 12,345 |"
    assert len(bench.format_table([], [1]).splitlines()) == 2


def _toy(n: int, hw=(32, 32), classes: int = 2, seed: int = 0):
    from twin.train.data import CropArrays

    rng = np.random.default_rng(seed)
    y = np.arange(n, dtype=np.int64) % classes
    base = np.where(y[:, None] == 0, [40, 60, 200], [220, 120, 50]).astype(np.float64)
    x = np.clip(base[:, None, None, :] + rng.normal(0, 12, (n, *hw, 3)), 0, 255).astype(np.uint8)
    return CropArrays(x, y, np.full(n, -1), np.zeros(n, np.int64))


def test_one_tiny_cell_trains_for_its_budget_and_is_measured() -> None:
    args = argparse.Namespace(seed=0, budget_s=0.5, batch_size=8, lr=2e-3, no_augment=False,
                              threads=[1], infer_batch=16)
    train, val = _toy(24), _toy(20, seed=1)
    row = bench.run_cell("occupancy", "small_cnn", (32, 32), train, val, args)
    assert row["arch"] == "small_cnn" and row["input_hw"] == [32, 32]
    assert row["params"] > 100_000
    assert 0.5 <= row["train_seconds"] < 5 and row["crops_seen"] >= 8 and row["steps"] >= 1
    assert row["train_crops_per_s"] == pytest.approx(row["crops_seen"] / row["train_seconds"],
                                                     rel=0.01)
    assert row["infer_crops_per_s_1t"] > 0 and row["val_crops"] == 20
    assert 0.0 <= row["val_accuracy"] <= 1.0
    json.dumps(row)  # the row goes into the JSON as it is


@pytest.mark.skipif(not (REAL_DATA / "manifest.json").is_file(),
                    reason=f"no data set at {REAL_DATA} (set TWIN_ARCH_BENCH_DATA)")
def test_main_runs_a_one_cell_grid_on_a_real_data_set(tmp_path, capsys) -> None:
    out = tmp_path / "a.json"
    assert bench.main(["--data", str(REAL_DATA), "--archs", "small_cnn", "--scales", "0.5",
                       "--budget-s", "1", "--max-train", "2", "--max-val", "1",
                       "--out", str(out)]) == 0
    results = json.loads(out.read_text())
    assert results["settings"]["train"]["images"] == 2 and results["settings"]["val"]["images"] == 1
    assert [r["arch"] for r in results["rows"]] == ["small_cnn"]
    assert results["rows"][0]["input_hw"] == [100, 50]
    assert "cpu_count" in results["machine"]
    assert "| small_cnn | 100x50 |" in capsys.readouterr().out
