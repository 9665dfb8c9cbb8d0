"""Streaming access to a data set: samples decoded on demand, shards opened lazily.

:class:`SyntheticDataset` is a torch-free, Dataset-like view (``len``, indexing, iteration) of a
data set folder, optionally of one split. It reads the manifest, opens a shard only when one of
its samples is asked for, keeps few shards open, and never loads the data set whole.
:class:`StoredSample` decodes the image, label map and depth when asked, and cuts the
occupancy and piece crops on read with :mod:`twin.perception.crops`, from the stored image and
the board geometry that :func:`twin.perception.projection.project_board` gives for the stored
board pose and camera: the one geometry recognition uses at run time.
"""

from __future__ import annotations

import json
import os
from collections import OrderedDict
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

import chess
import cv2
import numpy as np

from twin import config
from twin.datagen.errors import DatasetError
from twin.datagen.manifest import Manifest, read_manifest
from twin.datagen.codec import decode_image
from twin.core.piece_classes import LABEL_SYMBOLS
from twin.datagen.shards import ShardFile, shard_name
from twin.perception import crops
from twin.perception.projection import BoardImageGeometry, project_board


class StoredSample:
    """One sample as stored; heavy fields are decoded on demand.

    Args:
        row: Field -> stored value (:data:`twin.datagen.shards.FIELDS`).
    """

    def __init__(self, row: dict):
        self.row = row

    def __getattr__(self, name: str):
        try:
            return self.__dict__["row"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def board(self) -> chess.Board:
        """The position."""
        return chess.Board(self.row["fen"])

    @property
    def white_to_move(self) -> bool:
        """Whether White is to move."""
        return self.row["fen"].split()[1] == "w"

    def image(self, bgr: bool = False) -> np.ndarray:
        """Decode the image: (H, W, 3) uint8, RGB (or OpenCV's BGR)."""
        img = decode_image(self.row["image"], cv2.IMREAD_COLOR)
        return img if bgr else img[..., ::-1].copy()

    def image_bytes(self) -> bytes:
        """The stored (encoded) image."""
        return np.asarray(self.row["image"], np.uint8).tobytes()

    def label_map(self) -> np.ndarray:
        """Decode the label map (H, W) uint8: square + 1 on pieces, 255 robot/distractors."""
        return decode_image(self.row["labels"], cv2.IMREAD_UNCHANGED)

    def instance_mask(self, square: chess.Square) -> np.ndarray:
        """Return the (H, W) boolean mask of the piece on a square (all false if none)."""
        return self.label_map() == square + 1

    def depth(self) -> np.ndarray | None:
        """Decode the depth map (H, W) in metres, or None if the data set stores none."""
        if "depth" not in self.row:
            return None
        return decode_image(self.row["depth"], cv2.IMREAD_UNCHANGED).astype(np.float32) / 1000.0

    def pose(self) -> config.BoardPose:
        """The true board pose."""
        x, y, yaw, z = (float(v) for v in self.row["board_pose"])
        return config.BoardPose(x=x, y=y, yaw=yaw, z=z)

    def geometry(self) -> BoardImageGeometry:
        """The board in this image: the true board pose projected through the true camera."""
        return project_board(self.pose(), self.row["K"], self.row["T_world_cam"])

    def occupancy(self) -> np.ndarray:
        """(64,) whether each square holds a piece."""
        return np.asarray(self.row["pieces"]) >= 0

    def piece_symbols(self) -> dict[chess.Square, str]:
        """Square -> FEN symbol of its piece."""
        return {sq: LABEL_SYMBOLS[c] for sq, c in enumerate(self.row["pieces"]) if c >= 0}

    def occupancy_crops(self, squares: Iterable[chess.Square] = chess.SQUARES) -> np.ndarray:
        """Cut the 100 x 100 occupancy crops (N, 100, 100, 3) RGB of some squares."""
        return crops.occupancy_crops(self.image(), self.geometry(), list(squares))

    def piece_crops(self, squares: Iterable[chess.Square] | None = None) -> np.ndarray:
        """Cut the 100 x 200 piece crops (N, 200, 100, 3) RGB of some squares (default: occupied)."""
        if squares is None:
            squares = [int(s) for s in np.flatnonzero(self.occupancy())]
        return crops.piece_crops(self.image(), self.geometry(), list(squares))

    def params(self) -> dict:
        """The randomized parameters of the image."""
        return json.loads(self.row["params"])


class SyntheticDataset:
    """A data set folder, as a sequence of samples read lazily.

    Args:
        folder: The data set folder.
        split: Only this split (``"train"``, ``"val"``, ``"test"``), or all.
        fields: Only these fields (default: all); e.g. leave out ``image`` to scan labels.
        max_open: Most shards kept open at a time.

    Raises:
        DatasetError: If the folder holds no readable data set.
    """

    def __init__(self, folder: str | os.PathLike, split: str | None = None,
                 fields: Sequence[str] | None = None, max_open: int = 2):
        self.folder = Path(folder)
        self.manifest: Manifest = read_manifest(self.folder)
        if split is not None and split not in self.manifest.split_counts():
            raise DatasetError(f"unknown split {split!r}: choose train, val or test")
        self.split = split
        self.fields = list(fields) if fields is not None else None
        self.indices = [i for i, p in enumerate(self.manifest.positions)
                        if split is None or p.split == split]
        self._shard_size = self.manifest.config.shard_size
        self._open: OrderedDict[int, ShardFile] = OrderedDict()
        self._max_open = max(1, max_open)

    def __len__(self) -> int:
        return len(self.indices)

    def shard(self, shard: int) -> ShardFile:
        """Return a shard, opened on first use (few are kept open)."""
        if shard in self._open:
            self._open.move_to_end(shard)
            return self._open[shard]
        path = self.folder / shard_name(shard)
        if not path.exists():
            raise DatasetError(f"{path} is missing: the data set is incomplete (run "
                               f"twin datagen --resume on it)")
        handle = ShardFile(path)
        self._open[shard] = handle
        while len(self._open) > self._max_open:
            self._open.popitem(last=False)[1].close()
        return handle

    def sample(self, index: int) -> StoredSample:
        """Return the sample of a data set index (whatever the split)."""
        if not 0 <= index < len(self.manifest.positions):
            raise IndexError(f"sample index {index} out of range")
        shard, row = divmod(index, self._shard_size)
        return StoredSample(self.shard(shard).read(row, self.fields))

    def __getitem__(self, i: int) -> StoredSample:
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError(f"index {i} out of range for {len(self)} samples")
        return self.sample(self.indices[i])

    def __iter__(self) -> Iterator[StoredSample]:
        for index in self.indices:
            yield self.sample(index)

    def column(self, name: str) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yield (sample indices, values) of one small field, shard by shard (split applied)."""
        wanted = set(self.indices)
        for shard, (start, stop) in enumerate(self.manifest.config.shard_ranges()):
            rows = [i for i in range(start, stop) if i in wanted]
            if not rows:
                continue
            values = self.shard(shard).column(name)
            yield np.array(rows), values[np.array(rows) - start]

    def available(self) -> list[int]:
        """Return the shards that exist on disk."""
        return [k for k in range(len(self.manifest.shards()))
                if (self.folder / shard_name(k)).exists()]

    def close(self) -> None:
        """Close every open shard."""
        for handle in self._open.values():
            handle.close()
        self._open.clear()

    def __enter__(self) -> "SyntheticDataset":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
