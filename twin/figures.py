"""The one way the package's figures are drawn and written: matplotlib's Agg backend, PNG, atomic.

Every unit that draws a chart (training curves, a data set's class balance, the localization
curve; the grasp benchmark's charts do the same in :mod:`twin.closedloop.report`) takes its
pyplot from :func:`pyplot` and writes through :func:`save_png`, so that

* no display is needed and none is opened (Agg, chosen before pyplot is first imported);
* matplotlib is loaded only when a figure is drawn: importing a module that can draw costs
  nothing, and this floor-1 module stays free of heavy imports;
* a figure is written whole or not at all (:func:`twin.files.write_atomic`): a picture beside a
  run's results is never a truncated PNG, and one that exists is kept until the new one is done;
* every figure has the same resolution (:data:`DPI`), legible at 100 % and small on disk, and a
  known pixel size (``figsize * DPI``: no tight bounding box), which the tests check.
"""

from __future__ import annotations

import io
import os
from pathlib import Path

from twin.errors import OutputError
from twin.files import write_atomic

__all__ = ["DPI", "pyplot", "save_png"]

#: Dots per inch of every figure: 110 makes a 10 x 4 inch figure 1100 x 440 px.
DPI = 110


def pyplot():
    """Return ``matplotlib.pyplot`` on the Agg backend (imported on first use)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: str | os.PathLike) -> Path:
    """Write a figure as a PNG at :data:`DPI`, atomically, and close it.

    Returns:
        The path written.

    Raises:
        OutputError: If the file cannot be written (its folder is created when missing).
    """
    path = Path(path)
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=DPI)
    finally:
        pyplot().close(fig)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return write_atomic(path, buf.getvalue())
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
