"""HDF5 shards (twin.datagen.shards): the layout, the atomic writer on a full disk, and a
shard h5py cannot read."""

from __future__ import annotations

import errno
import json

import h5py
import pytest

from twin.datagen import shards
from twin.datagen.errors import DatasetError, DiskFullError
from twin.datagen.run import generate
from twin.files import is_disk_full

from datagen_sets import LABELLED, SMALL, rows as _rows

pytestmark = pytest.mark.slow


def test_shard_layout(labelled):
    with h5py.File(labelled / shards.shard_name(0)) as f:
        assert f.attrs["format"] == "chess-twin-datagen" and f.attrs["format_version"] == 1
        assert json.loads(f.attrs["config"])["seed"] == LABELLED.seed
        data = f[shards.GROUP]
        assert data["image"].chunks == (1,) and data["grid_px"].chunks == (1, 9, 9, 2)
        assert data["grid_px"].compression == "gzip"
        assert data["image"].attrs["encoding"] == "jpeg"


def test_disk_full_keeps_the_complete_shards(tmp_path, monkeypatch):
    real = shards._write_h5

    def fill_up(path, samples, attrs, image_format):
        if attrs["shard"] == 1:
            real(path, samples, attrs, image_format)  # a partial temp file, then no space,
            raise OSError("Can't write data (file write failed: time = x, filename = 'y', "
                          "errno = 28, error message = 'No space left on device')")  # as h5py
        real(path, samples, attrs, image_format)

    monkeypatch.setattr(shards, "_write_h5", fill_up)
    with pytest.raises(DiskFullError, match="full.*--resume"):
        generate(tmp_path / "full", SMALL, workers=0, progress=False)
    names = sorted(p.name for p in (tmp_path / "full").iterdir())
    assert names == ["manifest.json", shards.shard_name(0)]
    assert is_disk_full(OSError(errno.ENOSPC, "No space left on device"))
    monkeypatch.setattr(shards, "_write_h5", real)
    report = generate(tmp_path / "full", None, workers=0, resume=True, progress=False)
    assert report.made == 2 and report.total == 4
    assert [int(r["index"]) for r in _rows(tmp_path / "full")] == [0, 1, 2, 3]


def test_names_and_a_file_that_is_no_shard(tmp_path):
    assert shards.shard_name(12) == "shard_00012.h5"
    assert shards.is_temp(shards.temp_name(3)) and not shards.is_temp(shards.shard_name(3))
    junk = tmp_path / shards.shard_name(0)
    junk.write_bytes(b"\x89HDF not really" * 100)
    handle = shards.ShardFile(junk)
    with pytest.raises(DatasetError, match=r"cannot open shard .*shard_00000\.h5"):
        handle.read(0)
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.attrs["format"] = "something-else"
    with pytest.raises(DatasetError, match="is not a chess-twin-datagen shard"):
        shards.ShardFile(other).column("index")
    lacking = tmp_path / "lacking.h5"
    with h5py.File(lacking, "w") as f:
        f.attrs["format"] = "chess-twin-datagen"
        f.attrs["format_version"] = 1
        f.create_group(shards.GROUP)
    with pytest.raises(DatasetError, match=r"cannot read shard .*lacking\.h5"):
        shards.ShardFile(lacking).read(0, ["image"])
