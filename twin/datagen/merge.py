"""``twin datagen merge``: join the parts of a job array into one data set.

The parts (``twin datagen --shard I/N``, :mod:`twin.datagen.parts`) lie in one shared folder or
in several. The merge first checks everything and writes nothing until every check passed:
every part 0..N-1 is there (once), finished, and made with the same settings, and each of its
shards matches the SHA-256 its part recorded (:func:`twin.datagen.integrity.check_shard`). It
then copies the shards that lie elsewhere into the output folder (atomically, one at a time),
writes ``manifest.json`` with every shard's record and each part's run, and removes the part
manifests of the output folder, which ``manifest.json`` now holds. The merged folder is then the
folder one local run with the same settings makes: the same shard files, byte for byte, and the
same manifest but for ``runs`` (one per part: their times, machines and ``part``).
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from twin.datagen.errors import DatasetDirError, DatasetError, DiskFullError
from twin.datagen.integrity import check_shard
from twin.datagen.manifest import MANIFEST, Manifest, part_file_name, read_manifest
from twin.datagen.parts import config_diff, part_files
from twin.datagen.shards import shard_name
from twin.files import is_disk_full, write_atomic


@dataclass
class MergeReport:
    """What a merge did: the folder, its samples and shards, the parts, the shards copied."""

    folder: Path
    samples: int
    shards: int
    parts: int
    copied: int


def _gather(sources: list[Path]) -> dict[tuple[int, int], tuple[Path, Manifest]]:
    """Read the part manifests of every source folder: ``(I, N) -> (folder, manifest)``."""
    found: dict[tuple[int, int], tuple[Path, Manifest]] = {}
    for src in sources:
        if not src.is_dir():
            raise DatasetDirError(f"cannot merge {src}: it is not a folder")
        files = part_files(src)
        if not files:
            what = "a whole data set already" if (src / MANIFEST).exists() else "no part"
            raise DatasetDirError(f"cannot merge {src}: it holds {what} (no part_I_of_N.json)")
        for part, name in files.items():
            if part in found:
                raise DatasetDirError(f"part {part[0]}/{part[1]} is in both {found[part][0]} and "
                                      f"{src}; merge one of them")
            found[part] = (src, read_manifest(src, name))
    return found


def _check(found: dict[tuple[int, int], tuple[Path, Manifest]], sources: list[Path]) -> Manifest:
    """Check the parts make one whole data set; return part 0's manifest."""
    sizes = sorted({n for _, n in found})
    if len(sizes) > 1:
        a = next(p for p in found if p[1] == sizes[0])
        b = next(p for p in found if p[1] == sizes[1])
        raise DatasetError(f"the parts come from different splits: {part_file_name(a)} in "
                           f"{found[a][0]}, {part_file_name(b)} in {found[b][0]}")
    n = sizes[0]
    missing = [i for i in range(n) if (i, n) not in found]
    if missing:
        more = f" (and {len(missing) - 1} more)" if len(missing) > 1 else ""
        where = ", ".join(str(s) for s in sources)
        raise DatasetError(f"part {missing[0]}/{n} is missing{more}: no "
                           f"{part_file_name((missing[0], n))} in {where}; make it with "
                           f"twin datagen --shard {missing[0]}/{n} and the same options")
    first = found[(0, n)][1]
    for (i, _), (src, manifest) in sorted(found.items()):
        mine, theirs = manifest.config.to_dict(), first.config.to_dict()
        if mine != theirs or manifest.positions != first.positions:
            diff = config_diff(mine, theirs) or "positions"
            raise DatasetError(f"part {i}/{n} in {src} was made with other settings than part "
                               f"0/{n} in {found[(0, n)][0]} ({diff})")
        entries = manifest.shards()
        absent = [k for k in manifest.owned() if not (src / entries[k]["file"]).exists()
                  or "sha256" not in entries[k]]  # unrecorded: --resume checks and records it
        if absent or not manifest.complete:
            done = len(manifest.owned()) - len(absent)
            raise DatasetError(f"part {i}/{n} in {src} is unfinished ({done} of "
                               f"{len(manifest.owned())} shards); finish it with twin datagen "
                               f"--shard {i}/{n} --resume --out {src}")
        for k in manifest.owned():
            problem = check_shard(src / entries[k]["file"], entries[k], full=True)
            if problem is not None:
                raise DatasetError(f"damaged shard {src / entries[k]['file']}: it {problem}; "
                                   f"remake it with twin datagen --shard {i}/{n} --resume --out "
                                   f"{src}")
    return first


def _check_out(out: Path, sources: list[Path]) -> None:
    if out.exists() and not out.is_dir():
        raise DatasetDirError(f"cannot merge into {out}: it exists and is not a folder")
    if (out / MANIFEST).exists():
        raise DatasetDirError(f"cannot merge into {out}: it already holds a data set "
                              f"({MANIFEST})")
    if out.is_dir() and out.resolve() not in {s.resolve() for s in sources} and any(out.iterdir()):
        raise DatasetDirError(f"cannot merge into {out}: it is not empty and holds no part; "
                              f"choose a new or empty folder, or one of the parts' folders")


def _copy(src: Path, dst: Path) -> None:
    try:
        write_atomic(dst, lambda tmp: shutil.copyfile(src, tmp))
    except OSError as exc:
        if is_disk_full(exc):
            raise DiskFullError(f"the disk holding {dst.parent} is full: {dst.name} was not "
                                f"copied; the parts are untouched; free some space and merge "
                                f"again") from None
        raise


def merge_parts(sources: list[str | os.PathLike], out: str | os.PathLike | None = None
                ) -> MergeReport:
    """Join the parts in ``sources`` into the data set folder ``out`` (default: the only source).

    Raises:
        DatasetDirError: If a source holds no part, a part is in two sources, or ``out`` holds
            a data set or something else.
        DatasetError: If a part is missing, unfinished, made with other settings, or has a
            damaged shard (the line names it and the command that mends it).
        DiskFullError: If a copy does not fit (the shards copied so far are whole; the parts
            are untouched).
    """
    sources = [Path(s) for s in sources]
    if out is None:
        if len(sources) != 1:
            raise DatasetDirError("merging several folders needs --out DIR for the data set")
        out = sources[0]
    out = Path(out)
    found = _gather(sources)
    first = _check(found, sources)
    if _finished_before(out, found):
        return _drop_parts(out, first, len(found))
    _check_out(out, sources)
    out.mkdir(parents=True, exist_ok=True)
    merged = Manifest(first.config, first.positions, complete=True)
    copied = 0
    for (_, _), (src, manifest) in sorted(found.items()):
        for k in manifest.owned():
            name = shard_name(k)
            merged.records[name] = manifest.records[name]
            if src.resolve() != out.resolve():
                _copy(src / name, out / name)
                copied += 1
        merged.runs.extend(manifest.runs)
    try:
        merged.write(out)
    except OSError as exc:
        if is_disk_full(exc):
            raise DiskFullError(f"the disk holding {out} is full: {MANIFEST} was not written; "
                                f"the parts are untouched") from None
        raise
    report = _drop_parts(out, first, len(found))
    report.copied = copied
    return report


def _finished_before(out: Path, found: dict[tuple[int, int], tuple[Path, Manifest]]) -> bool:
    """Whether ``out`` holds the manifest.json of a merge of these very parts that was stopped
    before it removed the part manifests (then only that removal is left to do)."""
    if not (out / MANIFEST).is_file():
        return False
    merged = read_manifest(out)
    records = {name: m.records[name] for _, m in found.values()
               for name in map(shard_name, m.owned())}
    return merged.records == records and all((out / name).is_file() for name in records)


def _drop_parts(out: Path, first: Manifest, parts: int) -> MergeReport:
    """Remove the part manifests of ``out``, which its manifest.json now holds."""
    for part in part_files(out).values():
        (out / part).unlink()
    shards = len(read_manifest(out).records)
    return MergeReport(out, first.config.positions, shards, parts, 0)
