"""The localization error against hand-eye error (twin.perception.plots): the two sweeps come
from the curve's rows, refused fits are counted where they happened, bad rows are one clear
error, and ``benchmarks/localize.py --plot-only`` draws the committed results without a run."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from twin.errors import FigureDataError
from twin.figures import DPI
from twin.perception.plots import FIGSIZE, draw_hand_eye, hand_eye_series

ROOT = Path(__file__).resolve().parents[2]
SIZE = (round(FIGSIZE[0] * DPI), round(FIGSIZE[1] * DPI))


def _row(t: float, r: float, refused: int = 0, scenes: int = 10) -> dict:
    rng = np.random.default_rng([int(10 * t), int(100 * r)])
    mean = float(t + 8 * r + rng.uniform(0, 0.5))
    return {"translation_mm": t, "rotation_deg": r, "refused": refused, "scenes": scenes,
            "mean_mm": mean, "max_mm": mean + float(rng.uniform(0.1, 2))}


def test_the_sweeps_are_the_rows_sorted_with_the_error_free_row_in_both(tmp_path):
    rows = [_row(5, 0), _row(0, 0.5, refused=3), _row(0, 0), _row(1, 0), _row(2, 0.25),
            {"translation_mm": 9, "rotation_deg": 0, "refused": 0, "scenes": 0}]
    s = hand_eye_series(rows)
    t, r = s["translation_mm"], s["rotation_deg"]
    assert t["x"].tolist() == [0, 1, 5] and r["x"].tolist() == [0, 0.5]  # (2, 0.25): neither
    assert t["mean_mm"].tolist() == [rows[2]["mean_mm"], rows[3]["mean_mm"], rows[0]["mean_mm"]]
    assert r["max_mm"].tolist() == [rows[2]["max_mm"], rows[1]["max_mm"]]
    assert r["refused"].tolist() == [0, 3] and t["refused"].sum() == 0
    out = draw_hand_eye(rows, tmp_path / "he.png", target={"mean_mm": 1.0, "max_mm": 3.0})
    with Image.open(out) as img:
        assert img.format == "PNG" and img.size == SIZE


@pytest.mark.parametrize("rows, match", [
    ([], "no injected level"),
    ([{"translation_mm": 1, "rotation_deg": 0, "refused": 0, "scenes": 0}], "no injected level"),
    ([{"translation_mm": 1, "rotation_deg": 0, "scenes": 4, "mean_mm": 1.0}],
     "row 1 has no refused, max_mm"),
])
def test_rows_with_nothing_to_draw_are_one_clear_error(tmp_path, rows, match):
    with pytest.raises(FigureDataError, match=match):
        draw_hand_eye(rows, tmp_path / "he.png")
    assert not (tmp_path / "he.png").exists()


def _plot_only(out: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(ROOT / "benchmarks" / "localize.py"),
                           "--plot-only", "--out", str(out)], capture_output=True, text=True,
                          timeout=120, cwd=ROOT)


def test_the_benchmark_draws_its_committed_results_without_a_run(tmp_path):
    shutil.copy(ROOT / "benchmarks" / "results" / "localize.json", tmp_path / "localize.json")
    done = _plot_only(tmp_path / "localize.json")
    assert done.returncode == 0, done.stderr
    with Image.open(tmp_path / "localize_hand_eye.png") as img:
        assert img.format == "PNG" and img.size == SIZE
    missing = _plot_only(tmp_path / "none.json")
    assert missing.returncode == 2 and "--plot-only" in missing.stderr
    assert missing.stderr.strip().splitlines()[-1].startswith("localize.py: error: --plot-only:")
