"""Training data: crops streamed from the HDF5 shards, or held as arrays.

Synthetic data sets are read image by image through :class:`twin.datagen.reader.SyntheticDataset`,
which cuts the crops with :mod:`twin.perception.crops` from the stored image and board geometry:
the very functions recognition uses. An epoch visits the split's images in a seeded order, in
*chunks* of a few dozen images; a chunk's crops are decoded in a background thread while the
previous chunk trains, then shuffled in memory. A chunk is the unit of resume: a run killed in
the middle of one starts that chunk again. Memory holds one or two chunks, never the data set,
unless ``cache=True`` keeps every image's prepared crops once cut (when they fit in RAM).

Small sets (the piece-square set's sub-images, a validation split) are held whole as
:class:`CropArrays`.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from twin.datagen.reader import StoredSample, SyntheticDataset
from twin.core.piece_classes import LABEL_SYMBOLS as STORED_CLASSES
from twin.perception.errors import TrainingDataError
from twin.perception.network_input import prepare_crops
from twin.perception.tasks import Task
from twin.train.distributed import rank_share

__all__ = ["CropArrays", "sample_crops", "load_split", "SyntheticChunks", "ArrayChunks",
           "Prefetcher"]


@dataclass
class CropArrays:
    """Prepared crops and their labels.

    Attributes:
        x: (N, h, w, 3) uint8 at the network's input size.
        y: (N,) int64 class index in the task's classes.
        sample: (N,) data set index of the image each crop came from (-1 if not from one).
        square: (N,) python-chess square of each crop.
    """

    x: np.ndarray
    y: np.ndarray
    sample: np.ndarray
    square: np.ndarray

    def __len__(self) -> int:
        return len(self.y)

    @staticmethod
    def concat(parts: Sequence["CropArrays"], input_hw: tuple[int, int]) -> "CropArrays":
        """Join several (an empty sequence gives an empty set of that input size)."""
        parts = [p for p in parts if len(p)]
        if not parts:
            h, w = input_hw
            return CropArrays(np.zeros((0, h, w, 3), np.uint8), np.zeros(0, np.int64),
                              np.zeros(0, np.int64), np.zeros(0, np.int64))
        return CropArrays(*(np.concatenate([getattr(p, f) for p in parts])
                            for f in ("x", "y", "sample", "square")))

    def subset(self, keep: np.ndarray) -> "CropArrays":
        """Return the crops selected by an index or mask array."""
        return CropArrays(self.x[keep], self.y[keep], self.sample[keep], self.square[keep])


def _piece_label_map(task: Task) -> np.ndarray:
    return np.array([task.classes.index(symbol) for symbol in STORED_CLASSES], np.int64)


def sample_crops(sample: StoredSample, task: Task, input_hw: tuple[int, int],
                 index: int = -1) -> CropArrays:
    """Cut one stored image's crops for a task: all 64 squares (occupancy) or the occupied ones."""
    if task.name == "occupancy":
        squares = np.arange(64)
        labels = sample.occupancy().astype(np.int64)
        raw = sample.occupancy_crops(squares.tolist())
    else:
        stored = np.asarray(sample.row["pieces"])
        squares = np.flatnonzero(stored >= 0)
        if len(squares) == 0:
            return CropArrays.concat([], input_hw)
        labels = _piece_label_map(task)[stored[squares]]
        raw = sample.piece_crops(squares.tolist())
    x = prepare_crops(raw, input_hw)
    n = len(squares)
    return CropArrays(x, labels, np.full(n, index, np.int64), squares.astype(np.int64))


def _load(folder: os.PathLike, indices: Iterable[int], task: Task,
          input_hw: tuple[int, int], dataset: SyntheticDataset | None = None,
          cache: dict[int, CropArrays] | None = None) -> CropArrays:
    own = dataset is None
    ds = dataset or SyntheticDataset(folder)
    parts = []
    try:
        for i in sorted(int(i) for i in indices):
            part = cache.get(i) if cache is not None else None
            if part is None:
                part = sample_crops(ds.sample(i), task, input_hw, i)
                if cache is not None:
                    cache[i] = part
            parts.append(part)
        return CropArrays.concat(parts, input_hw)
    finally:
        if own:
            ds.close()


def split_indices(folder: os.PathLike, split: str, max_samples: int | None = None) -> list[int]:
    """Return the data set indices of a split (the first ``max_samples``, if given).

    Raises:
        TrainingDataError: The split is empty.
    """
    with SyntheticDataset(folder, split=split, fields=()) as ds:
        indices = list(ds.indices)
    if max_samples is not None:
        indices = indices[:max_samples]
    if not indices:
        raise TrainingDataError(f"{folder}: the {split} split holds no images")
    return indices


def load_split(folder: os.PathLike, split: str, task: Task, input_hw: tuple[int, int],
               max_samples: int | None = None, rank: int = 0,
               world_size: int = 1) -> CropArrays:
    """Load a whole split's crops (for validation and test sets); with ``world_size`` > 1,
    only every ``world_size``-th image from ``rank`` on (a rank's share, no repeats)."""
    indices = split_indices(folder, split, max_samples)[rank::world_size]
    return _load(folder, indices, task, input_hw)


class SyntheticChunks:
    """An epoch of a synthetic split as a sequence of chunks of images, in a seeded order.

    Args:
        folder: The data set folder.
        split: The split to train on.
        task: The task.
        input_hw: Network input size.
        chunk_images: Images per chunk.
        seed: Seed of the visiting order (epoch ``e`` uses ``(seed, e)``).
        max_samples: Use only the split's first images.
        cache: Keep every image's prepared crops in memory after the first epoch has cut them
            (the crops of an image do not change between epochs; augmentation comes after).
            Costs the split's crops at the input size in RAM (e.g. 35,000 piece crops at
            100 x 50 px: 0.5 GB) and spares decoding and warping every image every epoch.
        rank, world_size: Under torchrun, this process's rank and the number of processes:
            every rank walks the same chunks and reads its own share of each
            (:func:`twin.train.distributed.rank_share`). A rank's cache holds what it has cut:
            over the epochs, most of the split.
    """

    def __init__(self, folder: os.PathLike, split: str, task: Task, input_hw: tuple[int, int],
                 chunk_images: int = 64, seed: int = 0, max_samples: int | None = None,
                 cache: bool = False, rank: int = 0, world_size: int = 1):
        self.folder, self.task, self.input_hw = folder, task, input_hw
        self.indices = np.array(split_indices(folder, split, max_samples))
        self.chunk_images = max(1, chunk_images)
        self.seed = seed
        self.rank, self.world_size = rank, world_size
        self._dataset: SyntheticDataset | None = None
        self._cache: dict[int, CropArrays] | None = {} if cache else None

    def __len__(self) -> int:
        return -(-len(self.indices) // self.chunk_images)

    @property
    def images(self) -> int:
        """Images per epoch."""
        return len(self.indices)

    def chunk_indices(self, epoch: int, k: int) -> np.ndarray:
        """The data set indices of chunk ``k`` of an epoch (this rank's share of it)."""
        order = np.random.default_rng([self.seed, epoch]).permutation(self.indices)
        chunk = order[k * self.chunk_images:(k + 1) * self.chunk_images]
        return rank_share(chunk, self.rank, self.world_size)

    def load(self, epoch: int, k: int) -> CropArrays:
        """Decode and crop chunk ``k`` of an epoch."""
        if self._dataset is None:
            self._dataset = SyntheticDataset(self.folder)
        return _load(self.folder, self.chunk_indices(epoch, k), self.task, self.input_hw,
                     self._dataset, self._cache)

    def close(self) -> None:
        """Close the open shards."""
        if self._dataset is not None:
            self._dataset.close()
            self._dataset = None


class ArrayChunks:
    """Crops held in memory, as one chunk per epoch."""

    def __init__(self, arrays: CropArrays):
        if len(arrays) == 0:
            raise TrainingDataError("no training crops")
        self.arrays = arrays

    def __len__(self) -> int:
        return 1

    @property
    def images(self) -> int:
        return len(self.arrays)

    def load(self, epoch: int, k: int) -> CropArrays:
        return self.arrays

    def close(self) -> None:
        pass


class Prefetcher:
    """Loads the next chunk in a background thread while the current one trains."""

    def __init__(self, chunks):
        self.chunks = chunks
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="twin-chunks")
        self._pending: dict[tuple[int, int], object] = {}

    def request(self, epoch: int, k: int) -> None:
        """Start loading chunk ``k`` of an epoch (no-op if out of range or already asked)."""
        if 0 <= k < len(self.chunks) and (epoch, k) not in self._pending:
            self._pending[(epoch, k)] = self._pool.submit(self.chunks.load, epoch, k)

    def get(self, epoch: int, k: int) -> CropArrays:
        """Return chunk ``k`` of an epoch (loading it now if nobody asked before)."""
        self.request(epoch, k)
        return self._pending.pop((epoch, k)).result()

    def close(self) -> None:
        """Stop the thread and close the data."""
        for future in self._pending.values():
            future.cancel()
        self._pool.shutdown(wait=True)
        self.chunks.close()
