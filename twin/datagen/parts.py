"""Parts of a data set for job arrays (``twin datagen --shard I/N``): which shards a part makes,
and the folder checks of a part run.

A job array (SLURM's ``--array=0-7`` and the like) runs the same command N times, each with its
own 0-based task number I. Part I of N makes the shards whose number k has ``k % N == I``:
round robin, so that every part gets about as many images (the last shard, which may be short,
is the only unevenness) and the split depends on nothing but I, N and the data set's settings.
Every image depends only on the settings and its index, so the parts together hold the very
bytes one local run would write.

Each part keeps its own manifest, ``part_I_of_N.json``
(:func:`twin.datagen.manifest.part_file_name`), and never writes ``manifest.json``: N parts may
share one output folder (on a shared file system) without racing on one file, and a part
removes only its own leftover temporary files, never those another part is writing. ``twin datagen merge`` (:mod:`twin.datagen.merge`) checks
that every part is there and whole and writes ``manifest.json``.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from twin.datagen.errors import DatasetDirError, DiskFullError
from twin.datagen.manifest import MANIFEST, Manifest, part_file_name, read_manifest
from twin.datagen.settings import GenerationConfig
from twin.datagen.shards import is_temp
from twin.files import is_disk_full

#: A part's manifest file name, as written by :func:`part_file_name`.
_PART_FILE = re.compile(r"part_(\d+)_of_(\d+)\.json")
#: A shard's file name (:func:`twin.datagen.shards.shard_name`).
_SHARD_FILE = re.compile(r"shard_\d{5,}\.h5")


def part_files(folder: Path) -> dict[tuple[int, int], str]:
    """Return ``(I, N) -> file name`` of every part manifest in a folder."""
    if not folder.is_dir():
        return {}
    found = {}
    for name in os.listdir(folder):
        match = _PART_FILE.fullmatch(name)
        if match:
            found[(int(match[1]), int(match[2]))] = name
    return dict(sorted(found.items()))


def config_diff(mine: dict, theirs: dict) -> str:
    """Return the settings two configs differ in, as ``key: theirs there, mine asked``."""
    return ", ".join(f"{k}: {theirs.get(k)!r} there, {mine[k]!r} asked" for k in mine
                     if mine[k] != theirs.get(k))


def _is_part_entry(name: str) -> bool:
    """Whether a folder entry is something a part run writes (shards, part manifests, their
    temporary files), or an NFS client's ``.nfsXXXX`` stand-in for a file removed while open."""
    return bool(_SHARD_FILE.fullmatch(name) or _PART_FILE.fullmatch(name) or is_temp(name)
                or (name.startswith(".part_") and ".tmp-" in name) or name.startswith(".nfs"))


def prepare_part(folder: str | os.PathLike, cfg: GenerationConfig | None,
                 part: tuple[int, int], resume: bool) -> Manifest:
    """Check the output folder of part ``(I, N)`` and return its manifest (written if new).

    The folder may be new, or hold other parts of the same data set (a shared folder).

    Raises:
        DatasetDirError: If the folder holds a whole data set, something else, parts of another
            split or of other settings, this part while ``resume`` is not set, or not this part
            while it is; or if the data set has fewer shards than N.
    """
    folder = Path(folder)
    name = part_file_name(part)
    i, n = part
    if folder.exists() and not folder.is_dir():
        raise DatasetDirError(f"{folder} exists and is not a folder")
    entries = os.listdir(folder) if folder.is_dir() else []
    if MANIFEST in entries:
        raise DatasetDirError(f"{folder} holds a whole data set ({MANIFEST}); a --shard part "
                              f"goes into a new folder or one that holds only parts")
    others = part_files(folder)
    split = next((p for p in others if p[1] != n), None)
    if split is not None:
        raise DatasetDirError(f"{folder} holds parts of a split into {split[1]} "
                              f"({others[split]}), not {n}; put --shard {i}/{n} in another folder")
    strangers = [e for e in entries if not _is_part_entry(e)]
    if strangers:
        raise DatasetDirError(f"{folder} is not empty and holds no part of a data set "
                              f"({len(strangers)} other entries, such as {strangers[0]!r}); "
                              f"choose an empty or new folder, or the folder of the other parts")
    if name in entries:
        manifest = read_manifest(folder, name)
        if not resume:
            owned = manifest.owned()
            done = sum((folder / manifest.shards()[k]["file"]).exists() for k in owned)
            state = "complete" if manifest.complete and done == len(owned) else \
                f"unfinished: {done} of {len(owned)} shards"
            raise DatasetDirError(f"{folder} already holds part {i}/{n} ({state}); pass --resume "
                                  f"to complete it or choose another folder")
        if cfg is not None and cfg.to_dict() != manifest.config.to_dict():
            raise DatasetDirError(f"{folder / name} was made with other settings "
                                  f"({config_diff(cfg.to_dict(), manifest.config.to_dict())})")
        return manifest
    if resume or cfg is None:
        raise DatasetDirError(f"nothing to resume: {folder} holds no {name}; leave out --resume "
                              f"to make part {i}/{n}")
    shards = len(cfg.shard_ranges())
    if n > shards:
        raise DatasetDirError(f"--shard {i}/{n}: the data set has only {shards} shards of "
                              f"{cfg.shard_size} images, so some parts would make none; choose "
                              f"N <= {shards} or a smaller --shard-size")
    for other, other_name in others.items():
        theirs = read_manifest(folder, other_name).config.to_dict()
        if theirs != cfg.to_dict():
            raise DatasetDirError(f"{folder / other_name} (part {other[0]}/{n}) was made with "
                                  f"other settings ({config_diff(cfg.to_dict(), theirs)}); every "
                                  f"part must be made with the same options")
    from twin.datagen.positions import dataset_positions

    manifest = Manifest(cfg, dataset_positions(cfg.positions, cfg.seed, cfg.pgn), part=part)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        manifest.write(folder)
    except OSError as exc:
        if is_disk_full(exc):
            raise DiskFullError(f"the disk holding {folder} is full: {name} was not "
                                f"written") from None
        raise DatasetDirError(f"cannot write {folder / name}: {exc.strerror or exc}") from None
    return manifest
