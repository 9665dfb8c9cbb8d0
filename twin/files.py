"""File helpers shared by the data sets, the checkpoints and the command line: hashes and
atomic writes.

An atomic write goes to a temporary name beside the target, is flushed to disk, then renamed
over the target: a file that exists under its final name is whole, and an interrupted write
leaves the previous version (or nothing) and no temporary file.
"""

from __future__ import annotations

import errno
import hashlib
import json
import os
from collections.abc import Callable
from pathlib import Path


def sha256_file(path: str | os.PathLike) -> str:
    """Return the hex SHA-256 of a file, read in 1 MiB blocks."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def is_disk_full(exc: OSError) -> bool:
    """Whether an error means the disk is full (HDF5's errors carry errno only in their text)."""
    text = str(exc)
    return (exc.errno == errno.ENOSPC or "No space left on device" in text
            or f"errno = {errno.ENOSPC}," in text)


def temp_path(path: str | os.PathLike) -> Path:
    """Return the temporary name an atomic write of ``path`` uses (hidden, per process)."""
    path = Path(path)
    return path.with_name(f".{path.name}.tmp-{os.getpid()}")


def fsync_file(path: str | os.PathLike) -> None:
    """Flush a written file's data to disk."""
    with open(path, "rb+") as f:
        os.fsync(f.fileno())


def fsync_dir(path: str | os.PathLike) -> None:
    """Flush a folder's entries (a rename into it) to disk."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_atomic(path: str | os.PathLike, data: bytes | Callable[[Path], None], *,
                 fsync: bool = True) -> Path:
    """Write a file atomically: to :func:`temp_path`, flushed, then renamed over ``path``.

    Args:
        path: The file to write.
        data: The bytes, or a function that writes the temporary file it is given (for
            writers that want a path: ``torch.save``, h5py).
        fsync: Flush the file and the folder to disk before and after the rename.

    Returns:
        The path written.

    Raises:
        OSError: Whatever the write raised; the temporary file is removed first, and the
            previous file at ``path`` is untouched. :func:`is_disk_full` tells a full disk.
    """
    path = Path(path)
    tmp = temp_path(path)
    try:
        if callable(data):
            data(tmp)
        else:
            with open(tmp, "wb") as f:
                f.write(data)
        if fsync:
            fsync_file(tmp)
        os.replace(tmp, path)
        if fsync:
            fsync_dir(path.parent if str(path.parent) else ".")
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_json_atomic(path: str | os.PathLike, values, *, indent: int | None = 2,
                      sort_keys: bool = False, fsync: bool = True) -> Path:
    """Write ``values`` as JSON (a final newline) atomically, like :func:`write_atomic`."""
    text = json.dumps(values, indent=indent, sort_keys=sort_keys) + "\n"
    return write_atomic(path, text.encode(), fsync=fsync)
