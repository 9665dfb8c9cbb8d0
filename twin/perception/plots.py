"""Localization error against injected hand-eye calibration error, drawn.

The board is localized through the camera's pose in the world, which the robot knows only through
its hand-eye calibration: every error of that calibration moves the believed board. How much (in the
benchmark, a 1 mm offset about 1 mm; a quarter of a degree about 2 mm, through the lever of the
camera's distance to the board) decides how good a calibration the grasps need; a curve shows
that growth, and where the default consistency checks start to refuse fits, better than the
table ``benchmarks/localize.py`` prints.

:func:`hand_eye_series` turns the benchmark's ``hand_eye_curve`` rows into the plotted series
on its own, so that what is drawn can be checked without reading pixels; :func:`draw_hand_eye`
draws them. Both live in the package rather than in the benchmark script because the tests
import the package only (``benchmarks/`` is a folder of scripts, not importable), and because
the rows are the package's own measures (:mod:`twin.perception.hand_eye`,
:mod:`twin.perception.localization_errors`): any sweep that records them can be drawn.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from twin.errors import FigureDataError
from twin.figures import pyplot, save_png

__all__ = ["hand_eye_series", "draw_hand_eye", "FIGSIZE"]

#: Inches (width, height): two panels side by side, 1100 x 440 px at :data:`twin.figures.DPI`.
FIGSIZE = (10.0, 4.0)
#: The fields each row must have.
ROW_FIELDS = ("translation_mm", "rotation_deg", "refused", "scenes", "mean_mm", "max_mm")
#: The two sweeps: (key of the injected quantity, key that must be zero, axis label).
SWEEPS = (("translation_mm", "rotation_deg", "injected hand-eye translation error (mm)"),
          ("rotation_deg", "translation_mm", "injected hand-eye rotation error (deg)"))


def hand_eye_series(rows: Sequence[dict]) -> dict:
    """Return the two sweeps of a hand-eye curve: translation alone, rotation alone.

    Args:
        rows: ``hand_eye_curve`` of ``benchmarks/results/localize.json``: per injected level,
            ``translation_mm``, ``rotation_deg``, ``scenes``, ``refused`` (fits the default
            consistency checks refused; their error is that of a loose fit), ``mean_mm`` and
            ``max_mm`` (square-centre error).

    Returns:
        ``{"translation_mm": sweep, "rotation_deg": sweep}``; each sweep holds float arrays
        ``x`` (the injected level, rising), ``mean_mm``, ``max_mm``, ``refused``, ``scenes``.
        The error-free row (0, 0) starts both sweeps; a row with both errors non-zero belongs
        to neither and is not drawn.

    Raises:
        FigureDataError: No row with scenes, or a row without one of :data:`ROW_FIELDS`.
    """
    usable = []
    for k, row in enumerate(rows or ()):
        missing = [f for f in ROW_FIELDS if f not in row]
        if missing and row.get("scenes"):
            raise FigureDataError(f"hand-eye curve: row {k + 1} has no {', '.join(missing)}")
        if row.get("scenes"):
            usable.append(row)
    if not usable:
        raise FigureDataError("hand-eye curve: no injected level with a localized scene to draw")
    out = {}
    for key, other, _ in SWEEPS:
        sweep = sorted((r for r in usable if float(r[other]) == 0.0), key=lambda r: r[key])
        out[key] = {name: np.array([float(r[field]) for r in sweep]) for name, field in
                    (("x", key), ("mean_mm", "mean_mm"), ("max_mm", "max_mm"),
                     ("refused", "refused"), ("scenes", "scenes"))}
    return out


def draw_hand_eye(rows: Sequence[dict], path: str | os.PathLike, *, title: str = "",
                  target: dict | None = None) -> Path:
    """Write the hand-eye curve as a PNG: error against translation (left), rotation (right).

    The mean and the max square-centre error over the scenes are drawn per level; a level where
    the default checks refused some fits is ringed in red and labelled with how many.

    Args:
        rows: See :func:`hand_eye_series`.
        path: The PNG to write.
        title: The figure's title (the benchmark's settings, say).
        target: ``{"mean_mm", "max_mm"}``: the error-free targets, drawn as dotted lines.

    Returns:
        The path written.

    Raises:
        FigureDataError: See :func:`hand_eye_series`.
        OutputError: The file cannot be written.
    """
    series = hand_eye_series(rows)
    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=FIGSIZE, layout="constrained", sharey=True)
    refused_drawn = False
    for ax, (key, _, label) in zip(axes, SWEEPS):
        s = series[key]
        if len(s["x"]) == 0:
            ax.text(0.5, 0.5, "no level of this sweep", transform=ax.transAxes, ha="center")
        ax.plot(s["x"], s["mean_mm"], "-o", color="C0", markersize=5, label="mean")
        ax.plot(s["x"], s["max_mm"], "--^", color="C3", markersize=5, label="max")
        hit = s["refused"] > 0
        if hit.any():
            ax.scatter(s["x"][hit], s["max_mm"][hit], s=180, facecolors="none",
                       edgecolors="red", linewidths=1.5, zorder=3,
                       label=None if refused_drawn else "fits refused by the default checks")
            refused_drawn = True
            for x, y, n, of in zip(s["x"][hit], s["max_mm"][hit], s["refused"][hit],
                                   s["scenes"][hit]):
                ax.annotate(f"{int(n)} of {int(of)} refused", (x, y), xytext=(-8, 10),
                            textcoords="offset points", ha="right", fontsize=8, color="red")
        if target:
            for what, style in (("mean_mm", ":"), ("max_mm", "-.")):
                if what in target:
                    ax.axhline(target[what], color="0.5", linestyle=style, linewidth=1,
                               label=f"target {what[:-3]} < {target[what]:g} mm "
                                     f"(no injected error)")
        ax.set_xlabel(label)
        ax.grid(True, alpha=0.3)
        ax.margins(x=0.08)
    top = max(float(np.max(s["max_mm"], initial=0.0)) for s in series.values())
    axes[0].set_ylim(0, 1.18 * max(top, (target or {}).get("max_mm", 0.0), 1e-3))
    axes[0].set_ylabel("square-centre error (mm)")
    axes[0].set_title("translation alone")
    axes[1].set_title("rotation alone")
    handles, labels = [], []
    for ax in axes:
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    axes[0].legend(handles, labels, loc="upper left", fontsize=8)
    fig.suptitle(title or "localization error against injected hand-eye error")
    return save_png(fig, path)
