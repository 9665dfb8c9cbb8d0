"""The scale-out options of ``twin datagen`` (``--ray [ADDRESS]``, ``--shard I/N``) and its
``merge`` verb. Only the standard library is imported here; Ray and h5py load inside the work.

``--ray`` without an address starts a local Ray with ``--workers`` CPUs; with one it joins that
cluster (``auto``, ``HOST:6379`` from a node of the cluster, or ``ray://HOST:10001``, Ray's
client, which needs ``ray[client]``). ``--shard I/N`` makes part I (0-based) of N: the shards
numbered I modulo N, as the task of a job array (:mod:`twin.datagen.parts`); ``twin datagen
merge`` joins the parts (:mod:`twin.datagen.merge`). The two go together: each array task may
run its part on Ray.
"""

from __future__ import annotations

import argparse
import re

from twin.errors import TwinError

#: Ray's own address forms (``ray.init(address=...)``): a cluster, never a verb or a folder.
_RAY_ADDRESS = re.compile(r"auto|local|ray://\S+|\[?[\w.:-]+\]?:\d+")


def part_spec(text: str) -> tuple[int, int]:
    """argparse type of ``--shard``: ``"I/N"`` -> ``(I, N)`` with 0 <= I < N."""
    match = re.fullmatch(r"\s*(\d+)\s*/\s*(\d+)\s*", text)
    if not match:
        raise argparse.ArgumentTypeError(f"expected I/N, part I (from 0) of N parts, e.g. 0/4; "
                                         f"got {text!r}")
    i, n = int(match[1]), int(match[2])
    if n < 1:
        raise argparse.ArgumentTypeError(f"N must be at least 1, got {text!r}")
    if i >= n:
        raise argparse.ArgumentTypeError(
            f"part {i} of {n} does not exist: I counts from 0 to N-1 = {n - 1} (SLURM: "
            f"--array=0-{n - 1} gives $SLURM_ARRAY_TASK_ID 0..{n - 1})")
    return i, n


def add_scale_options(p: argparse.ArgumentParser) -> None:
    """Add ``--ray [ADDRESS]`` and ``--shard I/N`` to a generating parser."""
    p.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                   help="run the shards as Ray tasks (pip install 'chess-twin[scale]'): on the "
                        "Ray cluster at ADDRESS (auto, HOST:6379, ray://HOST:10001), or on a "
                        "local Ray with --workers CPUs when ADDRESS is left out; the folder "
                        "must be one every node sees")
    p.add_argument("--shard", type=part_spec, default=None, metavar="I/N",
                   help="make only part I (0-based) of N: the shards numbered I modulo N, for a "
                        "job array (--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT); "
                        "then join the parts with twin datagen merge")


def check_scale_args(args: argparse.Namespace) -> None:
    """Refuse a ``--ray`` value that is no Ray address (``--ray generate`` took the verb) or
    one where nothing answers, before the data set folder is touched."""
    if args.ray and not _RAY_ADDRESS.fullmatch(args.ray):
        raise TwinError(f"datagen: --ray {args.ray!r} is not a Ray address (auto, HOST:PORT or "
                        f"ray://HOST:PORT); put --ray after the other options, or write "
                        f"--ray=ADDRESS")
    if args.ray:
        from twin.datagen.ray_backend import check_reachable

        check_reachable(args.ray)


def manifest_name(args: argparse.Namespace) -> str:
    """Return the manifest file a run with these options reads and writes."""
    from twin.datagen.manifest import MANIFEST, part_file_name

    return MANIFEST if args.shard is None else part_file_name(args.shard)


def _cmd_merge(args: argparse.Namespace) -> int:
    from twin.datagen.merge import merge_parts

    report = merge_parts(args.dirs, args.out)
    print(f"{report.folder}: {report.samples} samples in {report.shards} shards, joined from "
          f"{report.parts} parts ({report.copied} shards copied)", flush=True)
    return 0


def add_merge_verb(verbs) -> None:
    """Add ``twin datagen merge DIR [DIR ...] [--out DIR]``."""
    merge = verbs.add_parser(
        "merge", help="join the parts of a job array (--shard I/N) into one data set",
        description="Check that every part 0..N-1 is there, finished, made with the same "
                    "settings and intact (each shard's SHA-256), then write manifest.json: the "
                    "data set one local run makes. Parts in several folders are copied into "
                    "--out; with one folder and no --out, the parts are joined where they lie.")
    merge.add_argument("dirs", metavar="DIR", nargs="+", help="folders holding the parts")
    merge.add_argument("--out", metavar="DIR", default=None,
                       help="the data set folder (default: the only DIR)")
    merge.set_defaults(func=_cmd_merge)
