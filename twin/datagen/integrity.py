"""Integrity of a data set's shards: the record the manifest keeps of each, and the checks.

When a shard is written its record goes into the manifest: ``samples`` (rows), ``bytes`` (file
size) and ``sha256`` (of the whole file). :func:`check_shard` compares a shard on disk with its
record: the size and the row count (cheap: ``twin datagen inspect``), or every byte's SHA-256
(``--verify``, ``--resume`` and the reader). A manifest written before records existed has
none: its shards are checked for being readable only, and reported as not verifiable.
"""

from __future__ import annotations

import os
from pathlib import Path

from twin.files import sha256_file

#: Keys of a shard's record in the manifest.
RECORD_KEYS = ("samples", "bytes", "sha256")


def shard_record(path: str | os.PathLike, samples: int) -> dict:
    """Return the manifest record of a shard just written: rows, size and SHA-256."""
    path = Path(path)
    return {"samples": int(samples), "bytes": path.stat().st_size, "sha256": sha256_file(path)}


def _structure_problem(path: Path, start: int, stop: int) -> str | None:
    """Open the shard with h5py and check its range and row count (None: sound)."""
    import h5py

    from twin.datagen.settings import FORMAT
    from twin.datagen.shards import GROUP

    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("format") != FORMAT:
                return f"is not a {FORMAT} shard"
            if (int(f.attrs["start"]), int(f.attrs["stop"])) != (start, stop):
                return (f"holds samples {int(f.attrs['start'])}..{int(f.attrs['stop'])}, the "
                        f"manifest says {start}..{stop}")
            rows = {name: len(ds) for name, ds in f[GROUP].items()}
    except Exception as exc:  # h5py raises OSError, KeyError, ValueError, RuntimeError...
        return f"cannot be read ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''})"
    wrong = {name: n for name, n in rows.items() if n != stop - start}
    if not rows or wrong:
        name, n = next(iter(wrong.items())) if wrong else ("data", 0)
        return f"holds {n} rows of {name}, the manifest says {stop - start} samples"
    return None


def check_shard(path: str | os.PathLike, entry: dict, *, full: bool) -> str | None:
    """Return what is wrong with a finished shard, or None if it matches its record.

    Args:
        path: The shard file (it must exist).
        entry: Its manifest entry: ``start``, ``stop`` and, when recorded, ``samples``,
            ``bytes``, ``sha256``.
        full: Read every byte and compare the SHA-256 (else: the size and the row count).

    Returns:
        A phrase to follow the shard's name ("is 10 bytes, the manifest says 20"), or None.
    """
    path = Path(path)
    size = path.stat().st_size
    if "bytes" in entry and size != entry["bytes"]:
        return f"is {size} bytes, the manifest says {entry['bytes']}"
    if "samples" in entry and entry["samples"] != entry["stop"] - entry["start"]:
        return f"has {entry['samples']} samples in the manifest, its range {entry['stop'] - entry['start']}"
    if full and "sha256" in entry:
        if sha256_file(path) != entry["sha256"]:
            return "has a SHA-256 other than the manifest's (its bytes changed)"
        return None  # the very bytes that were written, and checked, whole
    return _structure_problem(path, int(entry["start"]), int(entry["stop"]))


def damaged_message(folder: str | os.PathLike, problems: list[tuple[str, str]]) -> str:
    """Return the one-line report of damaged shards ``[(file, problem)]``."""
    file, problem = problems[0]
    others = len(problems) - 1
    more = f" (and {others} more damaged shard{'s' if others > 1 else ''})" if others else ""
    return (f"damaged shard {Path(folder) / file}: it {problem}{more}; run twin datagen --resume "
            f"--out {folder} to remake it")
