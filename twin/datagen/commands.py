"""``twin datagen``: make, inspect, preview and export synthetic data sets.

``twin datagen --pgn PATH --positions N --out DIR [--workers K --seed S --width W --height H]
[--resume]`` makes a data set (``twin datagen generate ...`` is the same); ``inspect``,
``preview`` and ``export`` are sub-verbs. Heavy modules are imported inside the commands.
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import os
from pathlib import Path

from twin.errors import TwinError

#: Defaults of a new data set (the paper's protocol: 5,000 positions at HD1080).
DEFAULT_POSITIONS = 5000


def _add_generate_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--pgn", metavar="PATH", default=None,
                   help="PGN file to draw positions from (default: seeded self-play)")
    p.add_argument("--positions", type=int, default=None, metavar="N",
                   help=f"number of positions, one image each (default {DEFAULT_POSITIONS})")
    p.add_argument("--out", metavar="DIR", default=None, help="data set folder (new or empty)")
    p.add_argument("--workers", type=int, default=None, metavar="K",
                   help="worker processes (default: one per CPU; 0 renders in this process)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="data set seed (default 0)")
    p.add_argument("--width", type=int, default=None, metavar="W", help="image width (default 1920)")
    p.add_argument("--height", type=int, default=None, metavar="H", help="image height (default 1080)")
    p.add_argument("--shard-size", type=int, default=None, metavar="N",
                   help="images per shard (default 100)")
    p.add_argument("--image-format", choices=("jpeg", "png"), default=None,
                   help="image encoding (default jpeg, at each image's drawn quality)")
    p.add_argument("--depth", action="store_true", default=None, help="store a depth map per image")
    p.add_argument("--shadow-size", type=int, default=None, metavar="PX",
                   help="shadow map side (default 1024)")
    p.add_argument("--msaa", type=int, default=None, metavar="N",
                   help="multisampling of the renders (default 0: the sensor blur anti-aliases)")
    p.add_argument("--resume", action="store_true",
                   help="complete the data set in --out (options left out are taken from it)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _requested(args: argparse.Namespace) -> dict:
    """Return the config values the user gave on the command line."""
    from twin.datagen.errors import PgnError

    given = {"positions": args.positions, "seed": args.seed, "width": args.width,
             "height": args.height, "shard_size": args.shard_size,
             "image_format": args.image_format, "depth": args.depth,
             "shadow_size": args.shadow_size, "samples": args.msaa}
    given = {k: v for k, v in given.items() if v is not None}
    for key in ("positions", "width", "height", "shard_size", "shadow_size"):
        if key in given and given[key] <= 0:
            raise TwinError(f"datagen: --{key.replace('_', '-')} must be positive, got {given[key]}")
    if given.get("seed", 0) < 0 or given.get("samples", 0) < 0:
        raise TwinError("datagen: --seed and --msaa must not be negative")
    if args.pgn is not None:
        pgn = Path(args.pgn).expanduser()
        if not pgn.is_file():
            raise PgnError(f"PGN file not found: {pgn}")
        given["pgn"] = str(pgn.resolve())
        given["pgn_sha256"] = _sha256(pgn)
    return given


def _config(args: argparse.Namespace):
    """Return the GenerationConfig to make (None: resume with the folder's own)."""
    from twin.datagen.manifest import MANIFEST, read_manifest
    from twin.datagen.settings import GenerationConfig

    given = _requested(args)
    out = Path(args.out)
    if args.resume and (out / MANIFEST).exists():
        base = read_manifest(out).config
        if "pgn" in given and given.get("pgn_sha256") == base.pgn_sha256:
            given["pgn"] = base.pgn  # the same file, perhaps by another path
        return dataclasses.replace(base, **given)
    given.setdefault("positions", DEFAULT_POSITIONS)
    return GenerationConfig(**given)


def _cmd_generate(args: argparse.Namespace) -> int:
    from twin.datagen.run import generate

    if args.out is None:
        raise TwinError("datagen: --out DIR is required to make a data set")
    cfg = _config(args)
    workers = (os.cpu_count() or 1) if args.workers is None else args.workers
    if workers < 0:
        raise TwinError(f"datagen: --workers must not be negative, got {workers}")
    report = generate(args.out, cfg, workers=workers, resume=args.resume,
                      progress=not args.no_progress)
    print(f"{report.folder}: {report.total} samples; this run made {report.made} in "
          f"{report.shards} shards, {report.seconds:.1f} s ({report.images_per_second:.2f} img/s)")
    return 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from twin.datagen.stats import dataset_stats, format_stats

    stats = dataset_stats(args.dir)
    print(json.dumps(stats, indent=1) if args.json else format_stats(stats))
    return 0


def _cmd_preview(args: argparse.Namespace) -> int:
    import cv2

    from twin.datagen.preview import draw_labels
    from twin.datagen.reader import SyntheticDataset
    from twin.errors import OutputError

    with SyntheticDataset(args.dir) as ds:
        if not 0 <= args.index < len(ds.manifest.positions):
            raise TwinError(f"datagen preview: index {args.index} out of range "
                            f"(0..{len(ds.manifest.positions) - 1})")
        image = draw_labels(ds.sample(args.index))
    out = Path(args.out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        ok = cv2.imwrite(str(out), image)
    except (OSError, cv2.error) as exc:
        raise OutputError(f"cannot write {out}: {exc}") from None
    if not ok:
        raise OutputError(f"cannot write {out} (is the suffix .png or .jpg?)")
    print(out)
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    from twin.datagen.export import export_chesscog

    count = export_chesscog(args.dir, args.out)
    print(f"{args.out}: {count} samples in chesscog's layout")
    return 0


def register(subparsers) -> None:
    """Add ``twin datagen`` and its sub-verbs."""
    dg = subparsers.add_parser(
        "datagen", help="make synthetic data sets of labelled positions (and inspect them)",
        description="Make a data set: twin datagen --pgn PATH --positions N --out DIR "
                    "[--workers K --seed S --width W --height H] [--resume]. "
                    "Sub-verbs: generate (the same), inspect, preview, export.")
    _add_generate_options(dg)
    dg.set_defaults(func=_cmd_generate)
    verbs = dg.add_subparsers(dest="datagen_command", parser_class=type(dg), metavar="[VERB]")

    gen = verbs.add_parser("generate", help="make or resume a data set (the default verb)")
    _add_generate_options(gen)
    gen.set_defaults(func=_cmd_generate)

    inspect = verbs.add_parser("inspect", help="counts, splits, class balance per type and square")
    inspect.add_argument("dir", metavar="DIR")
    inspect.add_argument("--json", action="store_true", help="print JSON")
    inspect.set_defaults(func=_cmd_inspect)

    preview = verbs.add_parser("preview", help="draw a sample's labels on its image")
    preview.add_argument("dir", metavar="DIR")
    preview.add_argument("--index", type=int, required=True, metavar="I")
    preview.add_argument("--out", required=True, metavar="PNG")
    preview.set_defaults(func=_cmd_preview)

    export = verbs.add_parser("export", help="write the data set in another tool's layout")
    export.add_argument("dir", metavar="DIR")
    export.add_argument("--out", required=True, metavar="DIR2")
    export.add_argument("--format", choices=("chesscog",), default="chesscog")
    export.set_defaults(func=_cmd_export)
