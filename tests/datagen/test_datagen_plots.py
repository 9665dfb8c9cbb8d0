"""A data set's class balance (twin.datagen.plots): the plotted counts are the stats', the PNG is
written at its size by ``twin datagen inspect --plot``, and stats with nothing to count, or an
unwritable picture, are one clear error."""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from PIL import Image

from datagen_sets import error_line
from twin.cli import main
from twin.datagen import shards
from twin.datagen.plots import FIGSIZE, balance_series, draw_balance
from twin.datagen.stats import CLASS_NAMES, dataset_stats
from twin.errors import FigureDataError
from twin.figures import DPI

SIZE = (round(FIGSIZE[0] * DPI), round(FIGSIZE[1] * DPI))


def _stats(seed: int = 1) -> dict:
    rng = np.random.default_rng(seed)
    per_split = {s: {c: int(rng.integers(0, 500)) for c in CLASS_NAMES}
                 for s in ("train", "val", "test")}
    per_split["test"] = {c: 0 for c in CLASS_NAMES}  # a split with no sample is left out
    return {"folder": "/data/set", "stored": 9, "classes": {
        "all": {c: sum(per_split[s][c] for s in per_split) for c in CLASS_NAMES}, **per_split}}


def test_the_counts_drawn_are_the_stats():
    stats = _stats()
    s = balance_series(stats)
    c = stats["classes"]
    assert s["splits"] == ["train", "val"]
    assert s["empty"] == [c["train"]["empty"], c["val"]["empty"]]
    assert s["occupied"] == [sum(c[k][p] for p in CLASS_NAMES if p != "empty")
                             for k in ("train", "val")]
    assert s["types"] == ["pawn", "knight", "bishop", "rook", "queen", "king"]
    assert s["white"] == [c["all"][p] for p in "PNBRQK"]
    assert s["black"] == [c["all"][p] for p in "pnbrqk"]
    assert s["squares"] == sum(c["all"].values())


@pytest.mark.parametrize("stats, match", [
    ({"folder": "x"}, "no class counts"),
    ({"classes": {"all": {"P": 1}}}, "lack N, B, R"),
    ({"folder": "/d/empty", "classes": {"all": {c: 0 for c in CLASS_NAMES}}},
     "/d/empty holds no stored sample"),
])
def test_stats_with_nothing_to_count_are_one_clear_error(tmp_path, stats, match):
    with pytest.raises(FigureDataError, match=match):
        draw_balance(stats, tmp_path / "balance.png")
    assert not (tmp_path / "balance.png").exists()


@pytest.mark.slow
def test_inspect_draws_the_balance_of_the_stored_labels(small_set, tmp_path, capsys):
    out = tmp_path / "pics" / "balance.png"
    assert main(["datagen", "inspect", str(small_set), "--json", "--plot", str(out)]) == 0
    captured = capsys.readouterr()
    assert f"class balance drawn in {out}" in captured.err
    with Image.open(out) as img:
        assert img.format == "PNG" and img.size == SIZE
    s = balance_series(dataset_stats(small_set))
    assert s["squares"] == 64 * 4 and sum(s["white"]) + sum(s["black"]) == sum(s["occupied"])

    assert main(["datagen", "inspect", str(small_set), "--plot", str(tmp_path)]) == 2
    assert "is a directory" in error_line(capsys)


@pytest.mark.slow
def test_inspect_of_a_set_with_no_stored_sample_refuses_to_draw(small_set, tmp_path, capsys):
    folder = tmp_path / "set"
    shutil.copytree(small_set, folder)
    for k in range(2):
        (folder / shards.shard_name(k)).unlink()
    assert main(["datagen", "inspect", str(folder), "--plot", str(tmp_path / "b.png")]) == 2
    assert "holds no stored sample to count" in error_line(capsys)
    assert not (tmp_path / "b.png").exists()
