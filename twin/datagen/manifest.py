"""``manifest.json``: what a data set is, which positions it shows, which shards make it up.

The manifest is written (atomically) before the first image is rendered, so that a killed run
can be resumed with exactly its positions and settings, and rewritten when the data set is
complete. Keys:

* ``format``, ``format_version``: :data:`twin.datagen.settings.FORMAT` and its version;
* ``config``: the :class:`~twin.datagen.settings.GenerationConfig`;
* ``positions``: ``[fen, split]`` per sample index;
* ``splits``: sample count per split;
* ``shards``: ``{"file", "start", "stop"}`` per shard, in index order, with ``samples``,
  ``bytes`` and ``sha256`` once the shard is written (:mod:`twin.datagen.integrity`; a manifest
  written before these were recorded lacks them, and its shards cannot be verified);
* ``complete``: whether every shard has been written;
* ``runs``: per generation run, the images made, the workers, the seconds, the machine.

A part of a data set made by a job array (``twin datagen --shard I/N``, :mod:`twin.datagen.parts`)
keeps the same manifest under its own name, :func:`part_file_name` (``part_I_of_N.json``), with
``part: [I, N]``: several parts write into one shared folder without racing on one file, and
``twin datagen merge`` (:mod:`twin.datagen.merge`) joins their records into ``manifest.json``.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from twin.datagen.errors import DatasetError
from twin.datagen.integrity import RECORD_KEYS
from twin.datagen.positions import SPLITS, Position
from twin.datagen.settings import FORMAT, FORMAT_VERSION, GenerationConfig
from twin.datagen.shards import shard_name
from twin.files import write_atomic

#: File name of the manifest in a data set folder.
MANIFEST = "manifest.json"


def part_file_name(part: tuple[int, int]) -> str:
    """Return the file name of the manifest of part ``(I, N)`` of a data set."""
    return f"part_{part[0]}_of_{part[1]}.json"


@dataclass
class Manifest:
    """The manifest of a data set.

    Attributes:
        config: The generation settings.
        positions: The position and split of each sample index.
        complete: Whether every shard exists.
        runs: One record per generation run.
        records: Shard file name -> ``{"samples", "bytes", "sha256"}`` of each shard written.
        part: ``(I, N)`` for the manifest of part I of N (its shards are those numbered I
            modulo N; ``complete`` is then that of the part); None for a whole data set.
    """

    config: GenerationConfig
    positions: list[Position]
    complete: bool = False
    runs: list[dict] = field(default_factory=list)
    records: dict[str, dict] = field(default_factory=dict)
    part: tuple[int, int] | None = None

    @property
    def file_name(self) -> str:
        """The manifest's file name in the data set folder."""
        return MANIFEST if self.part is None else part_file_name(self.part)

    def owned(self) -> list[int]:
        """Return the numbers of the shards this manifest makes (all, or those of its part)."""
        count = len(self.config.shard_ranges())
        return list(range(count)) if self.part is None else list(range(self.part[0], count,
                                                                         self.part[1]))

    def shards(self) -> list[dict]:
        """Return ``{"file", "start", "stop"}`` of every shard, with its record if it has one."""
        return [{"file": shard_name(k), "start": a, "stop": b,
                 **self.records.get(shard_name(k), {})}
                for k, (a, b) in enumerate(self.config.shard_ranges())]

    def unverifiable(self, present: list[str]) -> list[str]:
        """Return the shards of ``present`` (file names) that have no recorded SHA-256."""
        return [name for name in present if "sha256" not in self.records.get(name, {})]

    def split_counts(self) -> dict[str, int]:
        """Return the number of samples per split."""
        return {s: sum(p.split == s for p in self.positions) for s in SPLITS}

    def to_json(self) -> str:
        """Return the manifest as JSON text."""
        part = {} if self.part is None else {"part": list(self.part)}
        return json.dumps({
            "format": FORMAT, "format_version": FORMAT_VERSION, **part,
            "config": self.config.to_dict(),
            "splits": self.split_counts(),
            "shards": self.shards(),
            "complete": self.complete,
            "runs": self.runs,
            "positions": [[p.fen, p.split] for p in self.positions],
        }, indent=1)

    def write(self, folder: str | os.PathLike) -> Path:
        """Write ``manifest.json`` (or the part's file) atomically
        (:func:`twin.files.write_atomic`: temporary file, fsync, rename)."""
        return write_atomic(Path(folder) / self.file_name, self.to_json().encode())


def read_manifest(folder: str | os.PathLike, name: str = MANIFEST) -> Manifest:
    """Read a data set's manifest (``name``: a part's, :func:`part_file_name`).

    Raises:
        DatasetError: If there is none, or it is not a manifest of this format.
    """
    path = Path(folder) / name
    try:
        values = json.loads(path.read_text())
    except FileNotFoundError:
        raise DatasetError(f"{folder} is not a data set: it has no {name}") from None
    except (OSError, ValueError) as exc:
        raise DatasetError(f"cannot read {path}: {exc}") from None
    if not isinstance(values, dict) or values.get("format") != FORMAT:
        raise DatasetError(f"{path} is not a {FORMAT} manifest")
    try:
        version = int(values.get("format_version", -1))
    except (TypeError, ValueError):
        raise DatasetError(f"{path} is damaged: format_version "
                           f"{values.get('format_version')!r} is not a number") from None
    if version > FORMAT_VERSION:
        raise DatasetError(f"{path} has a newer format ({values['format_version']}) than this "
                           f"twin reads ({FORMAT_VERSION})")
    try:
        records = {s["file"]: {k: s[k] for k in RECORD_KEYS if k in s}
                   for s in values.get("shards", []) if "sha256" in s}
        return Manifest(config=GenerationConfig.from_dict(values["config"]),
                        positions=[Position(fen, split) for fen, split in values["positions"]],
                        complete=bool(values.get("complete", False)),
                        runs=list(values.get("runs", [])), records=records,
                        part=tuple(values["part"]) if "part" in values else None)
    except (KeyError, TypeError, ValueError) as exc:
        raise DatasetError(f"{path} is damaged: {exc}") from None
