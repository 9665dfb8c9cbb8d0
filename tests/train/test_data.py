"""Training data (twin.train.data): crops streamed from the shards match the stored labels, the
chunks of an epoch cover the split once, the cache cuts each image once, arrays and prefetching."""

from __future__ import annotations

import numpy as np
import pytest

from twin.perception.errors import TrainingDataError
from twin.perception.tasks import get_task
from twin.train.data import (ArrayChunks, CropArrays, Prefetcher, SyntheticChunks, load_split,
                             split_indices)


def test_streamed_crops_match_the_stored_labels(tiny):
    task = get_task("piece")
    chunks = SyntheticChunks(tiny, "train", task, (64, 32), 4, seed=1)
    seen = np.concatenate([chunks.chunk_indices(0, k) for k in range(len(chunks))])
    assert sorted(seen.tolist()) == sorted(chunks.indices.tolist())
    arrays = chunks.load(0, 0)
    from twin.datagen.reader import SyntheticDataset
    with SyntheticDataset(tiny) as ds:
        for i in np.unique(arrays.sample):
            symbols = ds.sample(int(i)).piece_symbols()
            mine = arrays.square[arrays.sample == i]
            assert sorted(mine.tolist()) == sorted(symbols)
            for sq, y in zip(mine, arrays.y[arrays.sample == i]):
                assert task.classes[y] == symbols[int(sq)]
    chunks.close()


def test_cached_chunks_cut_each_image_once(tiny, monkeypatch):
    from twin.train import data

    calls = []
    real = data.sample_crops
    monkeypatch.setattr(data, "sample_crops", lambda *a, **k: calls.append(1) or real(*a, **k))
    chunks = SyntheticChunks(tiny, "train", get_task("occupancy"), (32, 32), 4, cache=True)
    first = CropArrays.concat([chunks.load(0, k) for k in range(len(chunks))], (32, 32))
    n = len(calls)
    again = CropArrays.concat([chunks.load(1, k) for k in range(len(chunks))], (32, 32))
    assert n == chunks.images and len(calls) == n
    order_a, order_b = np.lexsort((first.square, first.sample)), np.lexsort((again.square, again.sample))
    assert np.array_equal(first.x[order_a], again.x[order_b])
    chunks.close()


def test_each_epoch_visits_the_split_in_its_own_seeded_order(tiny):
    chunks = SyntheticChunks(tiny, "train", get_task("occupancy"), (32, 32), 2, seed=4)
    assert len(chunks) == -(-chunks.images // 2)
    epoch = lambda e: np.concatenate([chunks.chunk_indices(e, k)  # noqa: E731
                                      for k in range(len(chunks))]).tolist()
    assert sorted(epoch(0)) == sorted(epoch(1)) == sorted(chunks.indices.tolist())
    assert epoch(0) != epoch(1)
    twin = SyntheticChunks(tiny, "train", get_task("occupancy"), (32, 32), 2, seed=4)
    assert twin.chunk_indices(1, 0).tolist() == epoch(1)[:2]
    limited = SyntheticChunks(tiny, "train", get_task("occupancy"), (32, 32), 2, max_samples=3)
    assert limited.images == 3 and limited.indices.tolist() == split_indices(tiny, "train")[:3]


def test_a_validation_split_has_64_occupancy_crops_per_image(tiny):
    val = load_split(tiny, "val", get_task("occupancy"), (32, 32), max_samples=1)
    assert val.x.shape == (64, 32, 32, 3) and val.x.dtype == np.uint8
    assert sorted(val.square.tolist()) == list(range(64))
    assert set(val.y.tolist()) <= {0, 1} and 0 < val.y.sum() <= 32  # a legal position's pieces
    with pytest.raises(TrainingDataError, match="the val split holds no images"):
        split_indices(tiny, "val", max_samples=0)


def test_crop_arrays_concat_and_subset(toy_arrays):
    a = toy_arrays(2, (8, 8), 2)
    empty = CropArrays.concat([], (8, 4))
    assert len(empty) == 0 and empty.x.shape == (0, 8, 4, 3)
    both = CropArrays.concat([a, empty, a], (8, 8))
    assert len(both) == 2 * len(a) and np.array_equal(both.y[len(a):], a.y)
    assert both.subset(both.y == 1).y.tolist() == [1] * 4


def test_array_chunks_and_the_prefetcher(toy_arrays):
    a = toy_arrays(2, (8, 8), 2)
    with pytest.raises(TrainingDataError, match="no training crops"):
        ArrayChunks(CropArrays.concat([], (8, 8)))
    chunks = ArrayChunks(a)
    assert len(chunks) == 1 and chunks.images == 4
    prefetch = Prefetcher(chunks)
    prefetch.request(0, 0)
    prefetch.request(0, 5)  # out of range: ignored
    assert prefetch.get(0, 0) is a and prefetch.get(3, 0) is a
    prefetch.close()
