"""What a data set holds: counts, splits, class balance per piece type and per square.

Reads only small label fields, shard by shard (no image is decoded), after checking every
stored shard against its manifest record (:mod:`twin.datagen.integrity`): its size and sample
count, or with ``verify`` the SHA-256 of every byte.
"""

from __future__ import annotations

import os
from collections import Counter
from pathlib import Path

import chess
import numpy as np

from twin.datagen.errors import DatasetError
from twin.datagen.integrity import check_shard, damaged_message
from twin.datagen.reader import SyntheticDataset
from twin.core.piece_classes import LABEL_SYMBOLS

#: Class names: the 12 piece symbols and "empty".
CLASS_NAMES = tuple(LABEL_SYMBOLS) + ("empty",)


def check_dataset(ds: SyntheticDataset, verify: bool) -> dict:
    """Check every stored shard against its manifest record; return the ``integrity`` report.

    Raises:
        DatasetError: If a shard is damaged (one line naming it, and how many others are).
    """
    present = [ds.manifest.shards()[k] for k in ds.available()]
    problems = []
    for entry in present:
        problem = check_shard(ds.folder / entry["file"], entry, full=verify)
        if problem is not None:
            problems.append((entry["file"], problem))
    if problems:
        raise DatasetError(damaged_message(ds.folder, problems))
    return {"checked": "sha256" if verify else "size and samples", "shards": len(present),
            "unverifiable": ds.manifest.unverifiable([e["file"] for e in present])}


def dataset_stats(folder: str | os.PathLike, verify: bool = False) -> dict:
    """Return counts, splits and class balance of a data set (the samples on disk).

    Args:
        folder: The data set folder.
        verify: Check every shard's SHA-256 (read every byte), not only its size and count.

    Returns:
        A JSON-ready dict: ``samples`` (planned), ``stored`` (in complete shards), ``shards``
        (stored / planned), ``bytes``, ``bytes_per_sample``, ``complete``, ``splits`` (stored
        per split), ``classes`` (square count per class, per split and overall), ``squares``
        (per class, an 8 x 8 grid of counts, rank 8 first as a board is printed),
        ``views`` (images per robot view), ``visibility`` (mean and 5th percentile over pieces),
        ``integrity`` (what was checked, the shards checked, those with no recorded SHA-256).

    Raises:
        DatasetError: If the folder holds no data set, or a shard is damaged.
    """
    folder = Path(folder)
    with SyntheticDataset(folder, verify="none") as ds:
        integrity = check_dataset(ds, verify)
        available = ds.available()
        planned = ds.manifest.shards()
        split_of = [p.split for p in ds.manifest.positions]
        classes = {s: Counter() for s in ("train", "val", "test")}
        squares = np.zeros((len(CLASS_NAMES), 64), np.int64)
        views: Counter = Counter()
        visibility = []
        stored = Counter()
        size = 0
        for shard in available:
            handle = ds.shard(shard)
            size += (folder / planned[shard]["file"]).stat().st_size
            pieces = handle.column("pieces")
            index = handle.column("index")
            for row, i in enumerate(index):
                split = split_of[int(i)]
                stored[split] += 1
                cls = np.where(pieces[row] < 0, len(LABEL_SYMBOLS), pieces[row])
                classes[split].update(CLASS_NAMES[c] for c in cls)
                squares[cls, np.arange(64)] += 1
            views.update(handle.column("view").tolist())
            vis = handle.column("visibility")
            visibility.append(vis[np.isfinite(vis)])
        vis_all = np.concatenate(visibility) if visibility else np.zeros(0)
        total = Counter()
        for counter in classes.values():
            total.update(counter)
        n = sum(stored.values())
        return {
            "folder": str(folder), "samples": len(ds.manifest.positions), "stored": n,
            "shards": [len(available), len(planned)], "bytes": size,
            "bytes_per_sample": size / n if n else 0.0, "complete": len(available) == len(planned),
            "image": f"{ds.manifest.config.width}x{ds.manifest.config.height} "
                     f"{ds.manifest.config.image_format}",
            "splits": dict(stored),
            "classes": {"all": {c: total[c] for c in CLASS_NAMES},
                        **{s: {c: classes[s][c] for c in CLASS_NAMES} for s in classes}},
            "squares": {c: squares[k].reshape(8, 8)[::-1].tolist() for k, c in enumerate(CLASS_NAMES)},
            "views": dict(views),
            "visibility": {"mean": float(vis_all.mean()) if len(vis_all) else None,
                           "p05": float(np.percentile(vis_all, 5)) if len(vis_all) else None},
            "integrity": integrity,
        }


def format_stats(stats: dict) -> str:
    """Return the stats as a short text report."""
    lines = [
        f"{stats['folder']}: {stats['stored']} of {stats['samples']} samples stored "
        f"({stats['shards'][0]}/{stats['shards'][1]} shards, "
        f"{'complete' if stats['complete'] else 'INCOMPLETE'}), {stats['image']}, "
        f"{stats['bytes'] / 1e6:.1f} MB ({stats['bytes_per_sample'] / 1e3:.0f} kB per sample)",
        "splits: " + ", ".join(f"{k} {v}" for k, v in stats["splits"].items()),
        "views: " + ", ".join(f"{k} {v}" for k, v in sorted(stats["views"].items())),
    ]
    check = stats["integrity"]
    how = ("SHA-256 of every byte" if check["checked"] == "sha256"
           else "size and sample count; --verify reads every byte")
    lines.append(f"integrity: {check['shards'] - len(check['unverifiable'])} shards match their "
                 f"manifest records ({how})")
    if check["unverifiable"]:
        lines.append(f"  {len(check['unverifiable'])} shards have no recorded SHA-256 (a manifest "
                     f"from an older twin): readable, but they cannot be verified")
    vis = stats["visibility"]
    if vis["mean"] is not None:
        lines.append(f"piece visibility: mean {vis['mean']:.3f}, 5th percentile {vis['p05']:.3f}")
    lines.append("squares per class:  " + " ".join(f"{c:>6s}" for c in CLASS_NAMES))
    for split in ("all", "train", "val", "test"):
        counts = stats["classes"][split]
        lines.append(f"  {split:5s}             " + " ".join(f"{counts[c]:6d}" for c in CLASS_NAMES))
    lines.append("occupied count per square (rank 8 at the top):")
    occupied = np.sum([np.array(stats["squares"][c]) for c in LABEL_SYMBOLS], axis=0)
    for r, row in enumerate(occupied):
        lines.append(f"  {8 - r} " + " ".join(f"{v:5d}" for v in row))
    lines.append("    " + " ".join(f"{chess.FILE_NAMES[f]:>5s}" for f in range(8)))
    return "\n".join(lines)
