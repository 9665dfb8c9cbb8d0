"""The figures' one writer (twin.figures): Agg, a PNG of figsize x DPI pixels written whole, the
figure closed, an unwritable path one OutputError that leaves the old file, and no matplotlib
loaded by importing the module."""

from __future__ import annotations

import subprocess
import sys

import pytest
from PIL import Image

from twin.errors import OutputError
from twin.figures import DPI, pyplot, save_png


def _figure(width: float = 3.0, height: float = 2.0):
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(width, height))
    ax.plot([0, 1], [1, 0])
    return plt, fig


def test_a_figure_is_written_at_its_size_and_closed(tmp_path):
    plt, fig = _figure()
    out = save_png(fig, tmp_path / "new" / "f.png")
    assert plt.get_backend().lower() == "agg" and fig.number not in plt.get_fignums()
    with Image.open(out) as img:
        assert img.format == "PNG" and img.size == (3 * DPI, 2 * DPI)
    assert [p.name for p in out.parent.iterdir()] == ["f.png"]  # no temporary left


def test_an_unwritable_path_is_one_output_error_and_touches_nothing(tmp_path):
    (tmp_path / "file").write_text("not a folder")
    _, fig = _figure()
    with pytest.raises(OutputError, match="cannot write .*file/f.png"):
        save_png(fig, tmp_path / "file" / "f.png")
    assert (tmp_path / "file").read_text() == "not a folder"


def test_importing_the_module_loads_no_matplotlib():
    code = "import sys, twin.figures; print('matplotlib' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60, check=True)
    assert done.stdout.strip() == "False"
