"""The small data sets the datagen tests share (made once per session in conftest.py) and
helpers to compare their rows."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from twin.datagen.reader import SyntheticDataset
from twin.datagen.settings import GenerationConfig

#: Markers are detectable at 960 x 540; 3 shards of 2 images.
LABELLED = GenerationConfig(positions=6, seed=11, width=960, height=540, shard_size=2)
#: The smallest useful data set, for worker and storage checks (with depth maps).
SMALL = GenerationConfig(positions=4, seed=5, width=320, height=180, shard_size=2, depth=True)
#: The cheapest set with an uneven split into parts: 5 images at 160 x 90 in 3 shards, the last
#: one short (part 0/2 makes shards 0 and 2, part 1/2 shard 1); for the scale-out tests.
TINY = GenerationConfig(positions=5, seed=3, width=160, height=90, shard_size=2)
#: Two short games, for the game set's names and positions.
TINY_PGN = """[Event "one"]
[White "A"]
[Black "B"]
[Result "*"]

1. e4 e5 2. Nf3 Nc6 3. Bb5 *

[Event "two"]
[White "C"]
[Black "D"]
[Result "*"]

1. d4 d5 2. c4 dxc4 *
"""


def rows(folder: Path) -> list[dict]:
    """Every stored row of a data set, in index order."""
    with SyntheticDataset(folder) as ds:
        return [dict(s.row) for s in ds]


def assert_same(a: list[dict], b: list[dict]) -> None:
    """Assert two lists of rows are equal field by field (NaN equal to NaN)."""
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for key in x:
            u, v = np.asarray(x[key]), np.asarray(y[key])
            assert u.dtype == v.dtype, key
            assert np.array_equal(u, v, equal_nan=u.dtype.kind == "f"), (x["index"], key)


def error_line(capsys) -> str:
    """The one ``twin: error:`` line a failed command printed on stderr."""
    err = capsys.readouterr().err
    assert err.startswith("twin: error: ") and err.count("\n") == 1, err
    return err


def shard_bytes(folder: Path) -> dict[str, bytes]:
    """Every shard file of a data set folder by name, as bytes (to compare two runs exactly)."""
    return {p.name: p.read_bytes() for p in sorted(folder.glob("shard_*.h5"))}


def manifest_without_runs(folder: Path) -> dict:
    """A folder's manifest.json without ``runs`` (the times and machines of the runs that made
    it): what two ways of making the same data set must agree on."""
    values = json.loads((folder / "manifest.json").read_text())
    values.pop("runs")
    return values
