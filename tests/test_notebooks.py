"""The notebooks in notebooks/: committed without outputs, and each one runs from top to bottom.

They are executed with nbclient on ipykernel's ``python3`` kernel, which jupyter_client starts
with this interpreter (``sys.executable``: the venv's Python; no ``ipykernel install`` needed),
in a temporary copy so that the run's ``out/`` folder lands in ``tmp_path``, at the small sizes
(``CHESS_TWIN_NOTEBOOK_SMALL=1``), rendering through EGL with one OpenMP thread.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import nbformat
import pytest

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
#: Seconds one cell may take (the slowest, the filmed move, takes under a minute on 2 cores).
CELL_TIMEOUT = 300
#: What each notebook must leave in out/NAME/small, and how many pictures it must show at least.
EXPECTED = {
    "quickstart": (["ready.png", "hover.png", "ready.json", "data/manifest.json", "preview.png",
                    "models/occupancy/best/model.pt", "models/piece/best/model.pt",
                    "models/occupancy/confusion_val.png", "recognized.json", "move.mp4"], 5),
    "grasp_benchmark": (["bench/summary.json", "bench/trials.jsonl", "bench/table.md",
                         "bench/chart.png"], 1),
    "short_game": (["game/game.pgn", "game/log.jsonl", "game/summary.json",
                    "game/explanations.txt", "game/timing.png"], 1),
}


def _notebooks() -> list[Path]:
    return sorted(NOTEBOOKS.glob("*.ipynb"))


def test_every_notebook_is_executed_here() -> None:
    assert {p.stem for p in _notebooks()} == set(EXPECTED)


@pytest.mark.parametrize("path", _notebooks(), ids=lambda p: p.stem)
def test_committed_notebooks_hold_no_outputs(path: Path) -> None:
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    assert code, "a notebook without code"
    for cell in code:
        assert cell.outputs == [] and cell.execution_count is None, cell.source[:60]
    assert nb.metadata.kernelspec.name == "python3"
    assert any("SMALL = " in cell.source for cell in code[:2]), "no size switch at the top"


def _images(nb) -> int:
    return sum("image/png" in out.get("data", {})
               for cell in nb.cells if cell.cell_type == "code" for out in cell.outputs)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_a_notebook_runs_at_the_small_size(name: str, tmp_path: Path,
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    from nbclient import NotebookClient

    copy = tmp_path / f"{name}.ipynb"
    shutil.copyfile(NOTEBOOKS / copy.name, copy)
    monkeypatch.setenv("MUJOCO_GL", "egl")
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    monkeypatch.setenv("CHESS_TWIN_NOTEBOOK_SMALL", "1")
    monkeypatch.delenv("CHESS_TWIN_NOTEBOOK_OUT", raising=False)
    monkeypatch.delenv("MPLBACKEND", raising=False)  # the kernel's inline backend shows figures
    nb = nbformat.read(copy, as_version=4)
    # Raises CellExecutionError, naming the cell and the exception, if any cell fails.
    NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    files, pictures = EXPECTED[name]
    out = tmp_path / "out" / name / "small"
    missing = [f for f in files if not (out / f).is_file() or (out / f).stat().st_size == 0]
    assert not missing, f"{name} did not write {missing}"
    assert _images(nb) >= pictures
    _check_contents(name, out)


def _check_contents(name: str, out: Path) -> None:
    """What the files say: the data set's size, a readable placement, an MP4, every trial."""
    import json

    import chess

    if name == "quickstart":
        manifest = json.loads((out / "data/manifest.json").read_text())
        assert manifest["complete"] and manifest["splits"] == {"train": 4, "val": 1, "test": 1}
        placement = json.loads((out / "recognized.json").read_text())["placement"]
        assert len(chess.BaseBoard(placement).piece_map()) <= 64
        assert (out / "move.mp4").read_bytes()[4:8] == b"ftyp"
    elif name == "short_game":
        summary = json.loads((out / "game/summary.json").read_text())
        assert summary["plies"] == 4 and summary["undetected_perception_errors"] == 0
        assert (out / "game/game.pgn").read_text().count("[Seed ") == 1
    else:
        summary = json.loads((out / "bench/summary.json").read_text())
        assert [(t["shift"], t["direction"]) for t in summary["trials"]] == \
            [("centre", "-"), ("edge", "up")]
