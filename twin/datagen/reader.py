"""Streaming access to a data set: samples decoded on demand, shards opened lazily.

:class:`SyntheticDataset` is a torch-free, Dataset-like view (``len``, indexing, iteration) of a
data set folder, optionally of one split. It reads the manifest, opens a shard only when one of
its samples is asked for, keeps few shards open, and never loads the data set whole.
:class:`StoredSample` decodes the image, label map and depth when asked, and cuts the
occupancy and piece crops on read with :mod:`twin.perception.crops`, from the stored image and
the board geometry that :func:`twin.perception.projection.project_board` gives for the stored
board pose and camera: the one geometry recognition uses at run time.

The first time a shard is opened it is checked against its manifest record
(:func:`twin.datagen.integrity.check_shard`; by default every byte's SHA-256): a shard that is
truncated, has flipped bytes or cannot be read by h5py is a :class:`DatasetError` whose one
line names the shard, never a wrong sample.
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
from twin.datagen.integrity import check_shard
from twin.datagen.manifest import Manifest, read_manifest
from twin.datagen.codec import decode_image
from twin.core.piece_classes import LABEL_SYMBOLS
from twin.datagen.shards import ShardFile, shard_name
from twin.perception import board_side, crops
from twin.perception.projection import BoardImageGeometry, project_board


class StoredSample:
    """One sample as stored; heavy fields are decoded on demand.

    Args:
        row: Field -> stored value (:data:`twin.datagen.shards.FIELDS`).
        source: Where the row comes from (the shard), named when a field cannot be decoded.
    """

    def __init__(self, row: dict, source: str | None = None):
        self.row = row
        self.source = source

    def _decode(self, name: str, flags: int) -> np.ndarray:
        try:
            return decode_image(self.row[name], flags)
        except ValueError:
            where = f" of sample {self.row.get('index', '?')} in {self.source}" if self.source else ""
            raise DatasetError(f"cannot decode the stored {name}{where}: the shard is "
                               f"damaged") from None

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
        img = self._decode("image", cv2.IMREAD_COLOR)
        return img if bgr else img[..., ::-1].copy()

    def image_bytes(self) -> bytes:
        """The stored (encoded) image."""
        return np.asarray(self.row["image"], np.uint8).tobytes()

    def label_map(self) -> np.ndarray:
        """Decode the label map (H, W) uint8: square + 1 on pieces, 255 robot/distractors."""
        return self._decode("labels", cv2.IMREAD_UNCHANGED)

    def instance_mask(self, square: chess.Square) -> np.ndarray:
        """Return the (H, W) boolean mask of the piece on a square (all false if none)."""
        return self.label_map() == square + 1

    def depth(self) -> np.ndarray | None:
        """Decode the depth map (H, W) in metres, or None if the data set stores none."""
        if "depth" not in self.row:
            return None
        return self._decode("depth", cv2.IMREAD_UNCHANGED).astype(np.float32) / 1000.0

    def pose(self) -> config.BoardPose:
        """The true board pose."""
        x, y, yaw, z = (float(v) for v in self.row["board_pose"])
        return config.BoardPose(x=x, y=y, yaw=yaw, z=z)

    def board_scale(self) -> float:
        """The board's size as a share of the robot's: its ``square_size`` (recorded in the
        parameters; other than 50 mm only in the wide domain's photos) over 50 mm."""
        if "params" not in self.row:
            raise DatasetError("the board's geometry needs the sample's params field (its "
                               "square size); read it with the params field")
        return float(self.params().get("square_size", config.SQUARE_SIZE)) / config.SQUARE_SIZE

    def geometry(self) -> BoardImageGeometry:
        """The board in this image: the true board pose projected through the true camera,
        at the board's size (:meth:`board_scale`)."""
        return project_board(self.pose(), self.row["K"], self.row["T_world_cam"],
                             scale=self.board_scale())

    def occupancy(self) -> np.ndarray:
        """(64,) whether each square holds a piece."""
        return np.asarray(self.row["pieces"]) >= 0

    def piece_symbols(self) -> dict[chess.Square, str]:
        """Square -> FEN symbol of its piece."""
        return {sq: LABEL_SYMBOLS[c] for sq, c in enumerate(self.row["pieces"]) if c >= 0}

    def seen(self) -> tuple[BoardImageGeometry, np.ndarray]:
        """The geometry the crops are cut from, as the recognizer cuts them: the board turned so
        that its edge nearest the camera is rank 1's, and ``at[square]``, the turned board's
        square over ``square`` (:func:`twin.perception.board_side.as_seen`; the robot's views
        stand on White's side, where nothing turns)."""
        return board_side.as_seen(self.geometry())

    def occupancy_crops(self, squares: Iterable[chess.Square] = chess.SQUARES) -> np.ndarray:
        """Cut the 100 x 100 occupancy crops (N, 100, 100, 3) RGB of some squares."""
        view, at = self.seen()
        return crops.occupancy_crops(self.image(), view, [int(at[s]) for s in squares])

    def piece_crops(self, squares: Iterable[chess.Square] | None = None) -> np.ndarray:
        """Cut the 100 x 200 piece crops (N, 200, 100, 3) RGB of some squares (default: occupied)."""
        if squares is None:
            squares = [int(s) for s in np.flatnonzero(self.occupancy())]
        view, at = self.seen()
        return crops.piece_crops(self.image(), view, [int(at[s]) for s in squares])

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
        verify: How a shard is checked against its manifest record the first time it is
            opened: ``"sha256"`` (every byte), ``"size"`` (size and row count) or ``"none"``.

    Raises:
        DatasetError: If the folder holds no readable data set; when a shard is opened, if it
            is damaged or cannot be read (the message names the shard).
    """

    def __init__(self, folder: str | os.PathLike, split: str | None = None,
                 fields: Sequence[str] | None = None, max_open: int = 2, verify: str = "sha256"):
        if verify not in ("sha256", "size", "none"):
            raise ValueError(f"verify must be sha256, size or none, got {verify!r}")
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
        self.verify = verify
        self._checked: set[int] = set()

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
        if self.verify != "none" and shard not in self._checked:
            problem = check_shard(path, self.manifest.shards()[shard],
                                  full=self.verify == "sha256")
            if problem is not None:
                raise DatasetError(f"damaged shard {path}: it {problem}; run twin datagen "
                                   f"--resume --out {self.folder} to remake it")
            self._checked.add(shard)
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
        handle = self.shard(shard)
        return StoredSample(handle.read(row, self.fields), str(handle.path))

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
