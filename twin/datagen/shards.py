"""HDF5 shards: the layout, the atomic writer and the lazy reader of one shard.

A shard holds the samples of one index range ``[start, stop)`` of a data set. Its root
attributes carry the format (``format``, ``format_version``), the range (``shard``, ``start``,
``stop``) and the data set's config as JSON (``config``). Its group ``data`` holds one dataset
per field, one row per sample, chunked one image per chunk; numeric fields are gzip-compressed,
encoded images are variable-length ``uint8`` rows (JPEG / PNG bytes, as compact as they come).
See :data:`FIELDS` and ``docs/datagen.md``.

A shard is written whole, to a hidden temporary name in the same folder, flushed and
``fsync``-ed, then renamed to its final name (atomic on POSIX; :func:`twin.files.write_atomic`):
a shard file that exists is complete.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import h5py
import numpy as np

from twin.datagen.errors import DatasetError, DiskFullError
from twin.datagen.settings import FORMAT, FORMAT_VERSION
from twin.files import is_disk_full, temp_path, write_atomic

if TYPE_CHECKING:  # the sample maker needs MuJoCo; readers of shards do not
    from twin.datagen.sample import Sample

#: Field -> (dtype, per-sample shape, description). ``bytes`` fields are vlen uint8 rows,
#: ``str`` fields vlen UTF-8 strings.
FIELDS: dict[str, tuple[object, tuple[int, ...], str]] = {
    "index": (np.int64, (), "index of the sample in the data set"),
    "seed": (np.int64, (), "the image's seed (randomization)"),
    "fen": (str, (), "position, full FEN (side to move: 2nd field)"),
    "split": (str, (), "train / val / test"),
    "view": (str, (), "robot view the camera was jittered around"),
    "image": (bytes, (), "encoded image (JPEG or PNG, see attribute encoding)"),
    "labels": (bytes, (), "PNG label map: square+1 on piece pixels, 255 robot/distractors"),
    "depth": (bytes, (), "16-bit PNG depth in mm (only with depth=true)"),
    "corners_px": (np.float32, (4, 2), "playing-area corners a1, h1, h8, a8 (px)"),
    "grid_px": (np.float32, (9, 9, 2), "grid points [file line, rank line] (px)"),
    "K": (np.float64, (3, 3), "camera intrinsics"),
    "T_world_cam": (np.float64, (4, 4), "camera pose in the world, OpenCV optical frame"),
    "board_pose": (np.float64, (4,), "board x, y (m), yaw (rad), top surface z (m)"),
    "joint_qpos": (np.float64, (9,), "7 arm + 2 finger joint positions"),
    "pieces": (np.int8, (64,), "class per square (index in PNBRQKpnbrqk), -1 empty"),
    "visible_px": (np.int32, (64,), "visible pixels of each piece"),
    "hidden_px": (np.int32, (64,), "pixels of each piece hidden or out of the image"),
    "visibility": (np.float32, (64,), "visible / (visible + hidden), NaN if empty"),
    "bbox": (np.int32, (64, 4), "bounding box x, y, w, h of each piece's visible pixels"),
    "offsets": (np.float32, (64, 2), "piece offset from its square centre, board frame (m)"),
    "yaws": (np.float32, (64,), "piece turn from facing the opponent (rad)"),
    "params": (str, (), "every randomized parameter, JSON"),
}
#: The group holding the fields.
GROUP = "data"


def shard_name(shard: int) -> str:
    """Return the file name of a shard."""
    return f"shard_{shard:05d}.h5"


def temp_name(shard: int) -> str:
    """Return the hidden temporary name a shard is written under (unique per process):
    :func:`twin.files.temp_path`'s name, ``.shard_NNNNN.h5.tmp-PID``."""
    return temp_path(shard_name(shard)).name


def is_temp(name: str) -> bool:
    """Whether a file name is a shard's temporary name."""
    return name.startswith(".shard_") and ".tmp-" in name


def _write_h5(path: Path, samples: Sequence["Sample"], attrs: dict, image_format: str) -> None:
    n = len(samples)
    with h5py.File(path, "w", libver="latest") as f:
        for key, value in attrs.items():
            f.attrs[key] = value
        group = f.create_group(GROUP)
        for name, (dtype, shape, doc) in FIELDS.items():
            values = [getattr(s, name) for s in samples]
            if name == "depth" and any(v is None for v in values):
                continue
            if dtype is bytes:
                ds = group.create_dataset(name, (n,), dtype=h5py.vlen_dtype(np.uint8), chunks=(1,))
                for i, v in enumerate(values):
                    ds[i] = np.frombuffer(v, np.uint8)
            elif dtype is str:
                ds = group.create_dataset(name, data=np.array(values, dtype=object),
                                          dtype=h5py.string_dtype(), chunks=(1,))
            else:
                data = np.asarray(values, dtype=dtype).reshape((n,) + shape)
                ds = group.create_dataset(name, data=data, chunks=(1,) + shape,
                                          compression="gzip" if shape else None,
                                          compression_opts=4 if shape else None)
            ds.attrs["description"] = doc
            if name == "image":
                ds.attrs["encoding"] = image_format


def write_shard(folder: Path, shard: int, start: int, stop: int, samples: Sequence["Sample"],
                config_json: str, image_format: str) -> Path:
    """Write a shard atomically: temporary name, fsync, rename, fsync of the folder.

    Raises:
        DiskFullError: If the disk is full (the temporary file is removed; nothing else is
            touched).
        OSError: For other write errors (the temporary file is removed).
    """
    folder = Path(folder)
    final = folder / shard_name(shard)
    attrs = {"format": FORMAT, "format_version": FORMAT_VERSION, "shard": shard,
             "start": start, "stop": stop, "config": config_json}
    try:
        # write_atomic writes to temp_name(shard) in the folder (the name is_temp recognizes).
        write_atomic(final, lambda tmp: _write_h5(tmp, samples, attrs, image_format))
    except OSError as exc:
        if is_disk_full(exc):
            raise DiskFullError(
                f"the disk holding {folder} is full: shard {shard} was not written; the shards "
                f"completed so far are kept; free some space and run again with --resume"
            ) from None
        raise
    return final


class ShardFile:
    """A shard opened for reading (lazily, on first access).

    Args:
        path: The shard file.
    """

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self._file: h5py.File | None = None

    @property
    def file(self) -> h5py.File:
        """The open HDF5 file."""
        if self._file is None:
            try:
                self._file = h5py.File(self.path, "r")
            except OSError as exc:
                raise DatasetError(f"cannot open shard {self.path}: {exc}") from None
            if self._file.attrs.get("format") != FORMAT:
                raise DatasetError(f"{self.path} is not a {FORMAT} shard")
            if int(self._file.attrs.get("format_version", -1)) > FORMAT_VERSION:
                raise DatasetError(f"{self.path} has a newer format than this twin reads")
        return self._file

    @property
    def start(self) -> int:
        """First sample index of the shard."""
        return int(self.file.attrs["start"])

    @property
    def stop(self) -> int:
        """One past the last sample index of the shard."""
        return int(self.file.attrs["stop"])

    def config(self) -> dict:
        """Return the data set config recorded in the shard."""
        return json.loads(self.file.attrs["config"])

    def fields(self) -> list[str]:
        """Return the fields the shard stores."""
        return list(self.file[GROUP].keys())

    def _damaged(self, exc: Exception) -> DatasetError:
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return DatasetError(f"cannot read shard {self.path}: {text} (the shard is damaged; run "
                            f"twin datagen --resume on its folder to remake it)")

    def read(self, row: int, fields: Sequence[str] | None = None) -> dict:
        """Return one row (0-based within the shard) as a dict of field -> value.

        Raises:
            DatasetError: If h5py cannot read it (the message names the shard).
        """
        try:
            group = self.file[GROUP]
            out = {}
            for name in fields or group.keys():
                value = group[name][row]
                if isinstance(value, bytes):
                    value = value.decode("utf-8")
                out[name] = value
        except DatasetError:
            raise
        except (OSError, KeyError, ValueError, RuntimeError, UnicodeDecodeError) as exc:
            raise self._damaged(exc) from None
        return out

    def column(self, name: str) -> np.ndarray:
        """Return one field for every row of the shard (small fields only: no images).

        Raises:
            DatasetError: If h5py cannot read it (the message names the shard).
        """
        try:
            data = self.file[GROUP][name][()]
        except DatasetError:
            raise
        except (OSError, KeyError, ValueError, RuntimeError) as exc:
            raise self._damaged(exc) from None
        if data.dtype == object:
            return np.array([v.decode("utf-8") if isinstance(v, bytes) else v for v in data],
                            dtype=object)
        return data

    def close(self) -> None:
        """Close the file."""
        if self._file is not None:
            self._file.close()
            self._file = None
