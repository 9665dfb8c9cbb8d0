"""Streaming access to a data set (twin.datagen.reader): lazy shards, crops cut on read, and a
damaged shard named in one line."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from twin.datagen import shards
from twin.datagen.errors import DatasetError
from twin.datagen.reader import StoredSample, SyntheticDataset
from twin.perception import crops

pytestmark = pytest.mark.slow


def flip_bytes(path, at: float = 0.5, count: int = 64) -> None:
    """Invert ``count`` bytes of a file at a fraction of its length (same size)."""
    data = bytearray(path.read_bytes())
    start = int(len(data) * at)
    data[start:start + count] = bytes(b ^ 0xFF for b in data[start:start + count])
    path.write_bytes(bytes(data))


def test_crops_of_empty_and_occupied_squares_differ(labelled):
    with SyntheticDataset(labelled) as ds:
        sample = max(ds, key=lambda s: int(np.sum(s.occupancy())))
    occ = sample.occupancy_crops()
    assert occ.shape == (64, 100, 100, 3)
    label_top = crops.occupancy_top_view(sample.label_map(), sample.geometry())
    spread = occ[:, 30:70, 30:70].reshape(64, -1, 3).std(axis=1).mean(axis=1)
    full = [sq for sq in range(64) if sample.occupancy()[sq] and sample.visibility[sq] > 0.8]
    empty = [sq for sq in range(64) if not sample.occupancy()[sq]]
    assert full and empty
    for sq in full:  # the crop centres on its own piece
        assert np.any(crops.occupancy_crop(label_top, sq)[30:70, 30:70] == sq + 1)
    for sq in empty:
        assert not np.any(crops.occupancy_crop(label_top, sq)[40:60, 40:60] == sq + 1)
    assert np.median(spread[full]) > 2 * np.median(spread[empty])
    pieces = sample.piece_crops()
    assert pieces.shape == (len(np.flatnonzero(sample.occupancy())), 200, 100, 3)


def test_reader_streams(labelled):
    with SyntheticDataset(labelled, max_open=1) as ds:
        assert len(ds) == 6 and not ds._open  # nothing opened up front
        seen = []
        for sample in ds:
            assert len(ds._open) <= 1
            seen.append(int(sample.index))
        assert seen == list(range(6))
        assert ds[-1].index == 5
        with pytest.raises(IndexError):
            ds[6]
    with SyntheticDataset(labelled, split="train", fields=["fen", "pieces"]) as train:
        assert len(train) == ds.manifest.split_counts()["train"]
        row = train[0].row
        assert set(row) == {"fen", "pieces"}


def test_a_damaged_shard_is_named_when_it_is_opened(small_set, tmp_path):
    folder = tmp_path / "set"
    shutil.copytree(small_set, folder)
    flip_bytes(folder / shards.shard_name(1))
    with SyntheticDataset(folder) as ds:
        assert int(ds.sample(1).index) == 1  # shard 0 is sound
        with pytest.raises(DatasetError, match=r"damaged shard .*shard_00001\.h5.*SHA-256"):
            ds.sample(2)
    with SyntheticDataset(folder, verify="size") as ds:  # the cheap check cannot see a flip
        ds.shard(1)
    path = folder / shards.shard_name(0)
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])  # truncated
    for verify in ("sha256", "size"):
        with SyntheticDataset(folder, verify=verify) as ds:
            with pytest.raises(DatasetError, match=r"shard_00000\.h5.*bytes, the manifest says"):
                ds.sample(0)
    with SyntheticDataset(folder, verify="none") as ds:  # h5py's own error, named
        with pytest.raises(DatasetError, match=r"cannot open shard .*shard_00000\.h5"):
            ds.sample(0)
    with pytest.raises(ValueError):
        SyntheticDataset(folder, verify="md5")


def test_a_stored_field_that_cannot_be_decoded_names_its_shard():
    sample = StoredSample({"index": 7, "image": np.frombuffer(b"not a jpeg", np.uint8)},
                          source="/x/shard_00003.h5")
    with pytest.raises(DatasetError, match=r"image of sample 7 in /x/shard_00003\.h5"):
        sample.image()
    assert sample.index == 7 and sample.source == "/x/shard_00003.h5"
    with pytest.raises(AttributeError):
        sample.labels_missing
