"""A data set's class balance, drawn: empty against occupied squares, and each piece by colour.

The classifiers learn what the data set shows them often: a set with few queens or knights of
one colour teaches those classes least, and the occupancy classifier's prior follows the share
of empty squares. ``twin datagen inspect DIR --plot PNG`` draws the counts
:func:`twin.datagen.stats.dataset_stats` already makes (square labels per class and split,
read without decoding an image), so that a skew is seen rather than read off a table of 13
columns.

:func:`balance_series` turns the stats into the plotted counts on its own, so that what is
drawn can be checked without reading pixels.
"""

from __future__ import annotations

import os
from pathlib import Path

import chess
import numpy as np

from twin.errors import FigureDataError
from twin.figures import pyplot, save_png

__all__ = ["balance_series", "draw_balance", "FIGSIZE", "SPLITS"]

#: Inches (width, height): two panels side by side, 1100 x 440 px at :data:`twin.figures.DPI`.
FIGSIZE = (10.0, 4.0)
#: The splits drawn in the occupancy panel, in this order (those holding no square are left out).
SPLITS = ("train", "val", "test")
#: Piece types in python-chess's order (pawn to king), with their names.
PIECE_TYPES = tuple((chess.piece_symbol(t).upper(), chess.piece_name(t)) for t in chess.PIECE_TYPES)


def balance_series(stats: dict) -> dict:
    """Return the plotted counts of a data set's stats.

    Args:
        stats: :func:`twin.datagen.stats.dataset_stats` (its ``classes``: square counts per class
            symbol and ``empty``, for ``all`` and each split).

    Returns:
        ``splits`` (the splits holding squares), ``empty`` and ``occupied`` (square counts per
        split, in that order), ``types`` (piece names, pawn to king), ``white`` and ``black``
        (square counts per type over all splits), ``squares`` (all squares counted).

    Raises:
        FigureDataError: The stats have no class counts, or count no square at all.
    """
    classes = stats.get("classes") if isinstance(stats, dict) else None
    if not classes or "all" not in classes:
        raise FigureDataError("class balance: the stats hold no class counts ('classes')")
    symbols = [s for s, _ in PIECE_TYPES] + [s.lower() for s, _ in PIECE_TYPES]
    missing = [c for c in symbols + ["empty"] if c not in classes["all"]]
    if missing:
        raise FigureDataError(f"class balance: the class counts lack {', '.join(missing)}")
    total = classes["all"]
    squares = int(sum(total[c] for c in symbols + ["empty"]))
    if squares == 0:
        raise FigureDataError(f"class balance: {stats.get('folder', 'the data set')} holds no "
                              f"stored sample to count")

    def occupied(counts: dict) -> int:
        return int(sum(counts.get(c, 0) for c in symbols))

    splits = [s for s in SPLITS if s in classes
              and occupied(classes[s]) + classes[s].get("empty", 0) > 0]
    return {"splits": splits,
            "empty": [int(classes[s].get("empty", 0)) for s in splits],
            "occupied": [occupied(classes[s]) for s in splits],
            "types": [name for _, name in PIECE_TYPES],
            "white": [int(total[s]) for s, _ in PIECE_TYPES],
            "black": [int(total[s.lower()]) for s, _ in PIECE_TYPES],
            "squares": squares}


def _label_bars(ax, bars) -> None:
    ax.bar_label(bars, labels=[f"{int(b.get_height()):,}" for b in bars], fontsize=8, padding=2)


def draw_balance(stats: dict, path: str | os.PathLike) -> Path:
    """Write the class balance as a PNG: occupancy per split left, pieces by colour right.

    Returns:
        The path written.

    Raises:
        FigureDataError: See :func:`balance_series`.
        OutputError: The file cannot be written.
    """
    s = balance_series(stats)
    plt = pyplot()
    fig, (ax_occ, ax_pc) = plt.subplots(1, 2, figsize=FIGSIZE, layout="constrained",
                                        gridspec_kw={"width_ratios": [2, 3]})
    x, w = np.arange(len(s["splits"])), 0.38
    _label_bars(ax_occ, ax_occ.bar(x - w / 2, s["empty"], w, label="empty", color="#9e9e9e"))
    _label_bars(ax_occ, ax_occ.bar(x + w / 2, s["occupied"], w, label="occupied",
                                   color="#1565c0"))
    ax_occ.set_xticks(x, [f"{name}\n{100 * o / max(1, e + o):.1f} %"
                          for name, e, o in zip(s["splits"], s["empty"], s["occupied"])])
    ax_occ.set_xlabel("split (share of squares occupied)")
    ax_occ.set_ylabel("squares")
    ax_occ.set_title("occupancy per split")
    ax_occ.legend(loc="upper right")

    x = np.arange(len(s["types"]))
    _label_bars(ax_pc, ax_pc.bar(x - w / 2, s["white"], w, label="white", color="#fafafa",
                                 edgecolor="#424242"))
    _label_bars(ax_pc, ax_pc.bar(x + w / 2, s["black"], w, label="black", color="#424242",
                                 edgecolor="#424242"))
    ax_pc.set_xticks(x, s["types"])
    ax_pc.set_xlabel("piece type")
    ax_pc.set_ylabel("squares")
    ax_pc.set_title("pieces by type and colour (all splits)")
    ax_pc.legend(loc="upper right")
    for ax in (ax_occ, ax_pc):
        ax.margins(y=0.15)
        ax.grid(True, axis="y", alpha=0.3)
        ax.set_axisbelow(True)
    name = Path(str(stats.get("folder", ""))).name or "data set"
    images = stats.get("stored")
    fig.suptitle(f"{name}: class balance of {s['squares']:,} squares"
                 + (f" in {images:,} images" if images is not None else ""))
    return save_png(fig, path)
