"""Training curves (twin.train.plots): the series are the epoch records', the PNG is written at
its size, a run without validation draws, an empty or broken history is one clear error, and a
training run writes curves.png beside its confusion matrix."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image

from twin.errors import FigureDataError
from twin.figures import DPI
from twin.train.data import ArrayChunks
from twin.train.plots import FIGSIZE, curve_series, draw_curves
from twin.train.trainer import TrainConfig, Trainer


def _history(n: int = 5, head: int = 2, val: bool = True) -> list[dict]:
    rng = np.random.default_rng(7)
    out = []
    for e in range(n):
        r = {"epoch": e + 1, "phase": "head" if e < head else "all",
             "train_loss": float(rng.uniform(0.1, 2)), "train_accuracy": float(rng.uniform())}
        if val:
            r.update(val_loss=float(rng.uniform(0.1, 2)), val_accuracy=float(rng.uniform()))
        out.append(r)
    return out


def _png_size(path) -> tuple[int, int]:
    with Image.open(path) as img:
        assert img.format == "PNG"
        img.verify()
        return img.size


def test_the_series_are_the_records_and_the_best_epoch_is_the_trainers():
    hist = _history()
    hist[1]["val_accuracy"] = hist[3]["val_accuracy"] = 0.99  # a tie: the lower loss wins
    hist[1]["val_loss"], hist[3]["val_loss"] = 0.8, 0.3
    s = curve_series(hist)
    assert s["epoch"].tolist() == [1, 2, 3, 4, 5]
    for key in ("train_loss", "train_accuracy", "val_loss", "val_accuracy"):
        assert s[key].tolist() == [h[key] for h in hist]
    assert s["phase_starts"] == [3] and s["best_epoch"] == 4
    hist[3]["val_loss"] = 0.8  # equal in both: the first of them, as the trainer keeps it
    assert curve_series(hist)["best_epoch"] == 2


def test_a_run_without_validation_draws_its_training_curves(tmp_path):
    hist = _history(3, head=0, val=False)
    s = curve_series(hist)
    assert np.isnan(s["val_loss"]).all() and s["best_epoch"] is None and s["phase_starts"] == []
    out = draw_curves(hist, tmp_path / "sub" / "curves.png", "occupancy small_cnn")
    assert _png_size(out) == (round(FIGSIZE[0] * DPI), round(FIGSIZE[1] * DPI))


@pytest.mark.parametrize("history, match", [
    ([], "no epoch records"),
    ([{"epoch": 1, "train_loss": 0.5}], "epoch record 1 has no train_accuracy"),
])
def test_an_empty_or_broken_history_is_one_clear_error(tmp_path, history, match):
    with pytest.raises(FigureDataError, match=match):
        draw_curves(history, tmp_path / "curves.png")
    assert not (tmp_path / "curves.png").exists()


def test_training_writes_the_curves_beside_the_confusion_matrix(tmp_path, toy_arrays):
    data = toy_arrays(3, (32, 32), 2)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_head=1, epochs_all=1,
                      batch_size=6, augment=False, input_hw_fixed=[32, 32])
    Trainer(cfg, tmp_path / "run", ArrayChunks(data), data, progress=False).run()
    run = tmp_path / "run"
    assert (run / "confusion_val.png").exists()
    assert _png_size(run / "curves.png") == (round(FIGSIZE[0] * DPI), round(FIGSIZE[1] * DPI))
    history = json.loads((run / "metrics.json").read_text())["history"]
    s = curve_series(history)
    assert s["phase_starts"] == [2] and all(math.isfinite(v) for v in s["val_loss"])


def test_confusion_shares_are_per_true_class_and_the_picture_is_written(tmp_path):
    from twin.train.plots import confusion_shares, draw_confusion

    m = np.array([[5, 0, 0], [1, 3, 0], [0, 0, 0]])
    share = confusion_shares(m)
    np.testing.assert_allclose(share, [[1, 0, 0], [0.25, 0.75, 0], [0, 0, 0]])
    path = draw_confusion(m, ("x", "y", "z"), tmp_path / "c.png", "t")
    width, height = _png_size(path)
    assert width > 300 and height > 300
    with Image.open(path) as img:  # the all-right first row's diagonal cell is green, not white
        colours = set(map(tuple, np.asarray(img.convert("RGB")).reshape(-1, 3).tolist()))
    assert any(g > 150 and r < 120 and b < 120 for r, g, b in colours)
    assert any(r == 255 and 60 < g < 240 and g == b for r, g, b in colours)  # the error: red


def test_a_confusion_matrix_that_does_not_fit_its_classes_is_one_clear_error(tmp_path):
    from twin.train.plots import draw_confusion

    with pytest.raises(FigureDataError, match="square"):
        draw_confusion(np.ones((2, 3)), ("a", "b"), tmp_path / "c.png")
    with pytest.raises(FigureDataError, match="2 rows for 3 classes"):
        draw_confusion(np.eye(2), ("a", "b", "c"), tmp_path / "c.png")
    assert not (tmp_path / "c.png").exists()
