"""A training run's pictures: the curves of loss and accuracy epoch by epoch, and the confusion
matrix.

A run's ``metrics.json`` holds one record per epoch (:meth:`twin.train.trainer.Trainer`); read as
numbers it says little about how a run went, drawn it shows at a glance whether the loss still
falls, whether validation follows training or parts from it (over-fitting), and what the change
from the head phase to the all-weights phase did. :func:`draw_curves` writes ``curves.png``
beside the validation confusion matrix from the very records ``metrics.json`` holds.

:func:`curve_series` turns the records into the plotted series on its own, so that what is
drawn can be checked without reading pixels.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from twin.errors import FigureDataError
from twin.figures import pyplot, save_png

__all__ = ["curve_series", "draw_curves", "confusion_shares", "draw_confusion", "FIGSIZE"]

#: Inches (width, height): two panels side by side, 1100 x 440 px at :data:`twin.figures.DPI`.
FIGSIZE = (10.0, 4.0)
_SERIES = ("train_loss", "train_accuracy", "val_loss", "val_accuracy")


def _number(value) -> float:
    return float("nan") if value is None else float(value)


def curve_series(history: Sequence[dict]) -> dict:
    """Return the plotted series of a run's per-epoch records.

    Args:
        history: The records of ``metrics.json`` (``epoch``, ``phase``, ``train_loss``,
            ``train_accuracy`` and, when the run validates, ``val_loss``, ``val_accuracy``).

    Returns:
        ``epoch`` (ints), ``train_loss``, ``train_accuracy``, ``val_loss``, ``val_accuracy``
        (float arrays, NaN where an epoch has no such value; accuracies as fractions), and
        ``phase_starts``: the epochs that begin a new phase after the first (the head-to-all
        switch), where the curves change slope on purpose; ``best_epoch``: the epoch the
        trainer keeps as best (highest validation accuracy, ties to the lower loss, the first
        of equals), None without validation.

    Raises:
        FigureDataError: No record, or a record without its epoch or training loss and accuracy.
    """
    if not history:
        raise FigureDataError("training curves: the run has no epoch records to draw")
    for k, record in enumerate(history):
        missing = [key for key in ("epoch", "train_loss", "train_accuracy") if key not in record]
        if missing:
            raise FigureDataError(f"training curves: epoch record {k + 1} has no "
                                  f"{', '.join(missing)}")
    series = {"epoch": np.array([int(r["epoch"]) for r in history])}
    for key in _SERIES:
        series[key] = np.array([_number(r.get(key)) for r in history])
    phases = [r.get("phase") for r in history]
    series["phase_starts"] = [int(r["epoch"]) for prev, r, phase in
                              zip(phases, history[1:], phases[1:]) if phase != prev]
    acc, loss = series["val_accuracy"], series["val_loss"]
    best = max((k for k in range(len(history)) if math.isfinite(acc[k])), default=None,
               key=lambda k: (acc[k], -loss[k] if math.isfinite(loss[k]) else -math.inf, -k))
    series["best_epoch"] = None if best is None else int(series["epoch"][best])
    return series


def draw_curves(history: Sequence[dict], path: str | os.PathLike, title: str = "") -> Path:
    """Write the training curves as a PNG: loss on the left, accuracy (%) on the right.

    Training is drawn solid, validation dashed; a dotted vertical line marks each phase change.
    A run without validation draws the training curves only.

    Returns:
        The path written.

    Raises:
        FigureDataError: See :func:`curve_series`.
        OutputError: The file cannot be written.
    """
    s = curve_series(history)
    plt = pyplot()
    from matplotlib.ticker import MaxNLocator

    fig, (ax_loss, ax_acc) = plt.subplots(1, 2, figsize=FIGSIZE, layout="constrained")
    marker = "o" if len(s["epoch"]) <= 30 else None
    for ax, what, scale in ((ax_loss, "loss", 1.0), (ax_acc, "accuracy", 100.0)):
        for split, style in (("train", "-"), ("val", "--")):
            y = s[f"{split}_{what}"] * scale
            if np.isfinite(y).any():
                ax.plot(s["epoch"], y, style, marker=marker, markersize=4,
                        label="training" if split == "train" else "validation")
        for epoch in s["phase_starts"]:
            ax.axvline(epoch - 0.5, color="0.5", linestyle=":", linewidth=1)
        ax.set_xlabel("epoch")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True, min_n_ticks=1))
        ax.set_xlim(s["epoch"][0] - 0.5, s["epoch"][-1] + 0.5)
    ax_loss.set_ylabel("cross-entropy loss (mean per crop)")
    ax_loss.set_title("loss")
    ax_acc.set_ylabel("accuracy (%)")
    ax_acc.set_title("accuracy")
    if s["phase_starts"]:
        ax_acc.annotate("phase 2: all weights", xy=(s["phase_starts"][0] - 0.5, 0),
                        xycoords=("data", "axes fraction"), xytext=(3, 4),
                        textcoords="offset points", fontsize=8, color="0.4")
    if s["best_epoch"] is not None:
        k = int(np.flatnonzero(s["epoch"] == s["best_epoch"])[0])
        acc = 100 * s["val_accuracy"][k]
        ax_acc.plot(s["best_epoch"], acc, "*", color="C1", markersize=12, zorder=3)
        note = f"best validation {acc:.2f} % at epoch {s['best_epoch']}"
    else:
        note = "no validation data"
    fig.suptitle(f"{title}: training curves ({note})" if title else f"training curves ({note})")
    return save_png(fig, path)


def confusion_shares(matrix) -> np.ndarray:
    """Return each row of a confusion matrix as shares of its true class (a row of zeros stays 0).

    Raises:
        FigureDataError: The matrix is not square.
    """
    m = np.asarray(matrix, float)
    if m.ndim != 2 or m.shape[0] != m.shape[1] or m.shape[0] == 0:
        raise FigureDataError(f"confusion matrix: expected a square matrix, got shape {m.shape}")
    return m / np.maximum(m.sum(1, keepdims=True), 1)


def draw_confusion(matrix, classes: Sequence[str], path: str | os.PathLike,
                   title: str = "") -> Path:
    """Write a confusion matrix as a PNG: rows true, columns predicted, each cell its count,
    shaded by its share of the true class (so a rare class's errors show as much as a common
    one's), the diagonal in green and the errors in red.

    Returns:
        The path written.

    Raises:
        FigureDataError: The matrix is not square or does not match the classes.
        OutputError: The file cannot be written.
    """
    share = confusion_shares(matrix)
    m = np.asarray(matrix)
    n = len(classes)
    if share.shape[0] != n:
        raise FigureDataError(f"confusion matrix: {share.shape[0]} rows for {n} classes")
    plt = pyplot()
    side = min(10.0, max(4.5, 2.0 + 0.55 * n))
    fig, ax = plt.subplots(figsize=(side + 1.0, side), layout="constrained")
    eye = np.eye(n, dtype=bool)
    rgb = np.ones((n, n, 3))
    rgb[eye] = np.stack([1 - 0.7 * share[eye], 1 - 0.25 * share[eye], 1 - 0.7 * share[eye]], -1)
    off = ~eye
    # any error at all is tinted (a 1-in-800 confusion would otherwise stay white), more by share
    tint = np.where(m[off] > 0, 0.2 + 0.8 * np.sqrt(share[off]), 0.0)
    rgb[off] = np.stack([np.ones(off.sum()), 1 - 0.8 * tint, 1 - 0.8 * tint], -1)
    ax.imshow(rgb, interpolation="nearest")
    for i in range(n):
        for j in range(n):
            if m[i, j] or i == j:
                ax.text(j, i, str(int(m[i, j])), ha="center", va="center",
                        fontsize=8 if n > 8 else 10)
    ax.set_xticks(range(n), [str(c) for c in classes], rotation=45 if n > 4 else 0,
                  ha="right" if n > 4 else "center")
    ax.set_yticks(range(n), [str(c) for c in classes])
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    total = m.sum()
    accuracy = np.trace(m) / total if total else float("nan")
    head = f"{title}\n" if title else ""
    ax.set_title(f"{head}confusion matrix: {int(total)} crops, {100 * accuracy:.2f} % right",
                 fontsize=10)
    return save_png(fig, path)
