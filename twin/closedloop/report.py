"""The benchmark's report: Table 3 beside the paper's, a Fig. 12-style chart, a heat map, a sweep.

* :func:`markdown_table`: the paper's layout (pawn, king; centre, shifted, halfway, edge, left,
  right, up, down), the twin's row under the paper's, each cell the fraction of conditions that
  were accurate or remedied; the twin's trial-level success rate below.
* :func:`plot_chart`: a Fig. 12-style bar chart of the conditions' categories (accurate,
  remedied, missed) per shift and direction, for each piece.
* :func:`plot_heatmap`: success over the square: each condition drawn where its piece stood on
  the square, coloured by its trial success rate.
* :func:`plot_sweep`: success against the shift in mm along each direction.

Charts use matplotlib's Agg backend (no display); it is imported when a chart is drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from twin import config
from twin.core.grasp_shifts import DIRECTIONS
from twin.files import write_atomic

COLUMNS = ("centre", "shifted", "halfway", "edge", "left", "right", "up", "down")
CATEGORY_COLOURS = {"accurate": "#2e7d32", "remedied": "#f9a825", "missed": "#c62828"}


def _pct(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.0f} %"


def markdown_table(summary: dict, title: str = "twin") -> str:
    """Return Table 3 in the paper's layout, the paper's row beside (above) the twin's."""
    table = summary["table"]
    head = "| piece | source | " + " | ".join(
        f"{c} (n={config.PAPER_TABLE3_N[c]})" for c in COLUMNS) + " |"
    lines = [head, "|" + "---|" * (len(COLUMNS) + 2)]
    for piece in sorted(set(table) | set(config.PAPER_TABLE3)):
        if piece not in table:
            continue
        paper = config.PAPER_TABLE3.get(piece, {})
        cells = table[piece]
        lines.append(f"| {piece} | paper | " + " | ".join(_pct(paper.get(c)) for c in COLUMNS)
                     + " |")
        lines.append(f"| {piece} | {title} | " + " | ".join(
            _pct(cells[c]["success"]) if c in cells else "-" for c in COLUMNS) + " |")
        lines.append(f"| {piece} | {title}, trials | " + " | ".join(
            _pct(cells[c]["trial_rate"]) if c in cells else "-" for c in COLUMNS) + " |")
    return "\n".join(lines) + "\n"


def _save(fig, path: Path) -> None:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    write_atomic(path, buf.getvalue())


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _per_piece(summary: dict, width: float, height: float):
    """Return pyplot, the figure, and (axis, piece, the piece's conditions) per piece."""
    plt = _pyplot()
    conds = summary["conditions"]
    pieces = sorted({c["piece"] for c in conds})
    fig, axes = plt.subplots(1, len(pieces), figsize=(width * len(pieces), height),
                             squeeze=False, layout="constrained")
    return plt, fig, [(ax, piece, [c for c in conds if c["piece"] == piece])
                      for ax, piece in zip(axes[0], pieces)]


def _finish(plt, fig, path: str | Path) -> None:
    _save(fig, Path(path))
    plt.close(fig)


def plot_chart(summary: dict, path: str | Path) -> None:
    """Write a Fig. 12-style chart: per piece, the categories of the conditions per shift and
    direction (stacked counts)."""
    plt, fig, panels = _per_piece(summary, 6, 4)
    for ax, piece, rows in panels:
        labels = []
        groups = []
        for shift in sorted({str(c["shift"]) for c in rows},
                            key=lambda s: min(c["shift_mm"] for c in rows if str(c["shift"]) == s)):
            for direction in ("-", *DIRECTIONS):
                cs = [c for c in rows if str(c["shift"]) == shift and c["direction"] == direction]
                if cs:
                    labels.append(shift if direction == "-" else f"{shift}\n{direction}")
                    groups.append(cs)
        x = np.arange(len(groups))
        bottom = np.zeros(len(groups))
        for cat, colour in CATEGORY_COLOURS.items():
            counts = np.array([sum(c["category"] == cat for c in cs) for cs in groups])
            ax.bar(x, counts, bottom=bottom, color=colour, label=cat)
            bottom += counts
        ax.set_xticks(x, labels, fontsize=7)
        ax.set_ylabel("conditions")
        ax.set_title(f"{piece}: conditions per shift and direction")
        ax.legend(fontsize=7)
    _finish(plt, fig, path)


def plot_heatmap(summary: dict, path: str | Path) -> None:
    """Write a heat map of success over the square: each condition where its piece stood."""
    plt, fig, panels = _per_piece(summary, 5, 4.2)
    half = config.SQUARE_SIZE / 2 * 1e3
    for ax, piece, rows in panels:
        cells: dict[tuple[float, float], list[float]] = {}
        for c in rows:
            d = DIRECTIONS.get(c["direction"], (0.0, 0.0))
            cells.setdefault((d[0] * c["shift_mm"], d[1] * c["shift_mm"]), []).append(c["rate"])
        xs = np.array([k[0] for k in cells])
        ys = np.array([k[1] for k in cells])
        rate = np.array([np.mean(v) for v in cells.values()])
        sc = ax.scatter(xs, ys, c=rate, cmap="RdYlGn", vmin=0, vmax=1, s=400, marker="s")
        for x, y, r in zip(xs, ys, rate):
            ax.annotate(f"{100 * r:.0f}", (x, y), ha="center", va="center", fontsize=7)
        ax.add_patch(plt.Rectangle((-half, -half), 2 * half, 2 * half, fill=False, lw=1.5))
        reach = max(half, float(np.max(np.abs(np.r_[xs, ys])))) + 5
        ax.set_xlim(-reach, reach)
        ax.set_ylim(-reach, reach)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm, towards the h-file)")
        ax.set_ylabel("y (mm, away from the robot)")
        ax.set_title(f"{piece}: trial success (%) where it stood")
        fig.colorbar(sc, ax=ax, fraction=0.046)
    _finish(plt, fig, path)


def plot_sweep(summary: dict, path: str | Path) -> None:
    """Write success (trial rate) against the shift in mm along each direction, per piece."""
    plt, fig, panels = _per_piece(summary, 5.5, 4)
    for ax, piece, rows in panels:
        centre = [c for c in rows if c["shift_mm"] == 0]
        for direction in DIRECTIONS:
            pts: dict[float, list[float]] = {}
            for c in rows:
                if c["direction"] == direction:
                    pts.setdefault(c["shift_mm"], []).append(c["rate"])
            if centre:
                pts.setdefault(0.0, []).extend(c["rate"] for c in centre)
            if len(pts) < 2:
                continue
            mm = sorted(pts)
            ax.plot(mm, [100 * np.mean(pts[m]) for m in mm], marker="o", label=direction)
        ax.set_xlabel("shift from the square centre (mm)")
        ax.set_ylabel("trial success (%)")
        ax.set_ylim(-5, 105)
        ax.set_title(f"{piece}: success against shift")
        ax.legend(fontsize=8)
    _finish(plt, fig, path)


def write_report(summary: dict, folder: str | Path, sweep: bool = False) -> list[Path]:
    """Write ``table.md``, ``chart.png``, ``heatmap.png`` (and ``sweep.png``); return the paths."""
    folder = Path(folder)
    paths = [folder / "table.md", folder / "chart.png", folder / "heatmap.png"]
    write_atomic(paths[0], markdown_table(summary).encode())
    plot_chart(summary, paths[1])
    plot_heatmap(summary, paths[2])
    if sweep:
        paths.append(folder / "sweep.png")
        plot_sweep(summary, paths[-1])
    return paths
