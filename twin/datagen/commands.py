"""``twin datagen``: make, inspect, preview and export synthetic data sets.

``twin datagen --pgn PATH --positions N --out DIR [--workers K --seed S --width W --height H]
[--resume]`` makes a data set (``twin datagen generate ...`` is the same); ``inspect``,
``preview`` and ``export`` are sub-verbs. ``piece-square`` and ``game`` render the real robot's
fine-tuning and test sets in a domain the synthetic set does not cover
(:mod:`twin.datagen.real_set`). Heavy modules are imported inside the commands.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
from pathlib import Path

from twin import config
from twin.arguments import check_writable
from twin.datagen.scale_cli import (add_merge_verb, add_scale_options, check_scale_args,
                                    manifest_name)
from twin.errors import OutputError, TwinError
from twin.files import sha256_file

#: Defaults of a new data set (the paper's protocol: 5,000 positions at HD1080).
DEFAULT_POSITIONS = 5000
#: What ``twin datagen --help`` says of a run.
GENERATE_DESCRIPTION = (
    "Make a data set: twin datagen --pgn PATH --positions N --out DIR [--workers K --seed S "
    f"--width W --height H] [--resume]. The default job is {DEFAULT_POSITIONS:,} positions at "
    f"{config.CAMERA_WIDTH} x {config.CAMERA_HEIGHT} on all cores (one worker per CPU); the plan "
    "(positions, size, workers, shards, folder) is printed before the rendering starts. Datagen "
    "draws any placement of pieces: a position need not be reachable in a game. Each shard's "
    "SHA-256 and sample count go into the manifest when it is written.")
#: The manifest's file name (:data:`twin.datagen.manifest.MANIFEST`, without importing h5py).
_MANIFEST = "manifest.json"


def _emit(text: str, file=None) -> None:
    """Print a command's output; a reader that went away (``| head``) ends it quietly."""
    stream = file or sys.stdout
    try:
        print(text, file=stream)
        stream.flush()
    except BrokenPipeError:
        # Python's advice: point the stream at devnull so that the flush at exit stays silent
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, stream.fileno())
        except (OSError, ValueError):
            pass
        finally:
            os.close(devnull)


def _note(line: str) -> None:
    """Print a line for the user on stderr (the plan, a damaged shard being remade)."""
    _emit(line, sys.stderr)


def _check_out_folder(out: Path, what: str) -> None:
    """Fail before any work if a folder to write cannot be created or written into."""
    if out.exists() and not out.is_dir():
        raise OutputError(f"cannot write {what} {out}: it exists and is not a folder")
    check_writable(out / _MANIFEST)


def _add_generate_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--pgn", metavar="PATH", default=None,
                   help="PGN file to draw positions from (default: seeded self-play)")
    p.add_argument("--positions", type=int, default=None, metavar="N",
                   help=f"number of positions, one image each (default {DEFAULT_POSITIONS})")
    p.add_argument("--out", metavar="DIR", default=None, help="data set folder (new or empty)")
    p.add_argument("--workers", type=int, default=None, metavar="K",
                   help="worker processes (default: one per CPU; 0 renders in this process)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="data set seed (default 0)")
    p.add_argument("--width", type=int, default=None, metavar="W",
                   help=f"image width (default {config.CAMERA_WIDTH})")
    p.add_argument("--height", type=int, default=None, metavar="H",
                   help=f"image height (default {config.CAMERA_HEIGHT})")
    p.add_argument("--shard-size", type=int, default=None, metavar="N",
                   help="images per shard (default 100)")
    p.add_argument("--image-format", choices=("jpeg", "png"), default=None,
                   help="image encoding (default jpeg, at each image's drawn quality)")
    p.add_argument("--depth", action="store_true", default=None, help="store a depth map per image")
    p.add_argument("--shadow-size", type=int, default=None, metavar="PX",
                   help="shadow map side (default 1024)")
    p.add_argument("--msaa", type=int, default=None, metavar="N",
                   help="multisampling of the renders (default 0: the sensor blur anti-aliases)")
    p.add_argument("--domain", choices=("robot", "wide"), default=None,
                   help="randomization preset: robot (default: the robot's hand camera, board "
                        "and set) or wide (also people's photos from any side, other boards and "
                        "sets, home light, a phone's processing; docs/datagen.md)")
    p.add_argument("--resume", action="store_true",
                   help="complete the data set in --out (options left out are taken from it); "
                        "every finished shard is re-checked by SHA-256 and a damaged one remade; "
                        "an error if --out holds no data set")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_scale_options(p)


def _requested(args: argparse.Namespace) -> dict:
    """Return the config values the user gave on the command line."""
    from twin.core.pgn import PgnError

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
        given["pgn_sha256"] = sha256_file(pgn)
    if args.domain is not None:
        from twin.datagen.domains import domain_ranges

        given["ranges"] = domain_ranges(args.domain)
    return given


def _config(args: argparse.Namespace):
    """Return the GenerationConfig to make (None: resume with the folder's own)."""
    from twin.datagen.manifest import read_manifest
    from twin.datagen.settings import GenerationConfig

    given = _requested(args)
    out = Path(args.out)
    if args.resume and (out / manifest_name(args)).exists():
        base = read_manifest(out, manifest_name(args)).config
        if "pgn" in given and given.get("pgn_sha256") == base.pgn_sha256:
            given["pgn"] = base.pgn  # the same file, perhaps by another path
        return dataclasses.replace(base, **given)
    given.setdefault("positions", DEFAULT_POSITIONS)
    return GenerationConfig(**given)


def _cmd_generate(args: argparse.Namespace) -> int:
    from twin.datagen.errors import DatasetDirError

    if args.out is None:
        raise TwinError("datagen: --out DIR is required to make a data set")
    out = Path(args.out)
    check_scale_args(args)
    if args.resume and not (out / manifest_name(args)).is_file():
        what = "does not exist" if not out.exists() else f"holds no {manifest_name(args)}"
        parts = sorted(out.glob("part_*_of_*.json")) if out.is_dir() else []
        hint = (f"it holds job-array parts ({parts[0].name}...): resume one with --shard I/N, "
                f"or join them with twin datagen merge {out}") if parts and args.shard is None \
            else "leave out --resume to make a new data set"
        raise DatasetDirError(f"nothing to resume: {out} {what}; {hint}")
    workers = (os.cpu_count() or 1) if args.workers is None else args.workers
    if workers < 0:
        raise TwinError(f"datagen: --workers must not be negative, got {workers}")
    _check_out_folder(out, "the data set folder")
    cfg = _config(args)
    from twin.datagen.run import generate
    from twin.scenes.render import check_image_size

    check_image_size(cfg.width, cfg.height)  # before the manifest is written

    report = generate(args.out, cfg, workers=workers, resume=args.resume,
                      progress=not args.no_progress, notify=_note, ray=args.ray, part=args.shard)
    _emit(f"{report.folder}: {report.total} samples; this run made {report.made} in "
          f"{report.shards} shards, {report.seconds:.1f} s ({report.images_per_second:.2f} img/s)")
    return 0


def _cmd_inspect(args: argparse.Namespace) -> int:
    from twin.datagen.stats import dataset_stats, format_stats

    if args.plot is not None:
        check_writable(args.plot)  # before the shards are read
    stats = dataset_stats(args.dir, verify=args.verify)
    _emit(json.dumps(stats, indent=1) if args.json else format_stats(stats))
    if args.plot is not None:
        from twin.datagen.plots import draw_balance

        _note(f"class balance drawn in {draw_balance(stats, args.plot)}")
    return 0


def _cmd_preview(args: argparse.Namespace) -> int:
    check_writable(args.out)
    import cv2

    from twin.datagen.preview import draw_labels
    from twin.datagen.reader import SyntheticDataset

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
    _emit(str(out))
    return 0


def _cmd_export(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if out.is_dir() and any(out.iterdir()):
        raise OutputError(f"cannot export to {out}: it is not an empty folder")
    _check_out_folder(out, "the export folder")
    from twin.datagen.export import export_chesscog

    count = export_chesscog(args.dir, args.out)
    _emit(f"{args.out}: {count} samples in chesscog's layout")
    return 0


def _add_real_set_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", metavar="DIR", required=True,
                   help="photo folder (new, or one this command made: completed, skipping the "
                        "photos already there)")
    p.add_argument("--width", type=int, default=config.CAMERA_WIDTH, metavar="W",
                   help=f"image width (default {config.CAMERA_WIDTH})")
    p.add_argument("--height", type=int, default=config.CAMERA_HEIGHT, metavar="H",
                   help=f"image height (default {config.CAMERA_HEIGHT})")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the sensor noise "
                   "(default 0)")
    p.add_argument("--images", metavar="GLOB-or-list", default=None,
                   help="render only these photos: comma-separated names and glob patterns")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _check_real_set_args(args: argparse.Namespace) -> None:
    if args.seed < 0:
        raise TwinError(f"datagen {args.datagen_command}: --seed must not be negative, got {args.seed}")


def _parse_games(text: str) -> list[int]:
    try:
        games = [int(t) for t in text.split(",") if t.strip()]
    except ValueError:
        raise TwinError(f"datagen game: --games must be game numbers like 1,2, got {text!r}") from None
    if not games:
        raise TwinError("datagen game: --games names no game")
    bad = [g for g in games if g < 1]
    if bad:
        raise TwinError(f"datagen game: game numbers are 1-based, got {bad[0]}")
    return games


def _command_line(args: argparse.Namespace, verb: str, extra: list[str]) -> list[str]:
    """Return the command line that makes this folder (recorded in its manifest)."""
    line = ["twin", "datagen", verb, *extra, "--out", str(args.out), "--width", str(args.width),
            "--height", str(args.height), "--seed", str(args.seed)]
    if args.images is not None:
        line += ["--images", args.images]
    return line


def _print_report(report) -> None:
    rate = f", {report.seconds_per_image:.2f} s per photo" if report.made else ""
    _emit(f"{report.folder}: {report.requested} photos requested, {report.made} rendered, "
          f"{report.skipped} already there; {report.seconds:.1f} s{rate}")


def _cmd_piece_square(args: argparse.Namespace) -> int:
    from twin.datagen.real_set import render_piece_square

    _check_real_set_args(args)
    report = render_piece_square(args.out, width=args.width, height=args.height, seed=args.seed,
                                 images=args.images, progress=not args.no_progress,
                                 argv=_command_line(args, "piece-square", []))
    _print_report(report)
    return 0


def _cmd_game(args: argparse.Namespace) -> int:
    from twin.datagen.real_set import render_game_set

    _check_real_set_args(args)
    games = _parse_games(args.games)
    report = render_game_set(args.out, args.pgn, games, width=args.width, height=args.height,
                             seed=args.seed, images=args.images, progress=not args.no_progress,
                             argv=_command_line(args, "game", ["--pgn", str(args.pgn),
                                                               "--games", args.games]))
    _print_report(report)
    return 0


def register(subparsers) -> None:
    """Add ``twin datagen`` and its sub-verbs."""
    dg = subparsers.add_parser(
        "datagen", help="make synthetic data sets of labelled positions (and inspect them)",
        description=GENERATE_DESCRIPTION + " Sub-verbs: generate (the same), inspect, preview, "
                    "export, merge (the parts of --shard I/N); "
                    "piece-square and game render the real robot's fine-tuning and game "
                    "sets.")
    _add_generate_options(dg)
    dg.set_defaults(func=_cmd_generate)
    verbs = dg.add_subparsers(dest="datagen_command", parser_class=type(dg), metavar="[VERB]")

    gen = verbs.add_parser("generate", help="make or resume a data set (the default verb)",
                           description=GENERATE_DESCRIPTION)
    _add_generate_options(gen)
    gen.set_defaults(func=_cmd_generate)

    inspect = verbs.add_parser(
        "inspect", help="check the shards; counts, splits, class balance per type and square",
        description="Check every shard against the manifest (size and sample count; --verify: "
                    "the SHA-256 of every byte), then print what the data set holds. A damaged "
                    "shard is an error naming it (exit status 2).")
    inspect.add_argument("dir", metavar="DIR")
    inspect.add_argument("--json", action="store_true", help="print JSON")
    inspect.add_argument("--verify", action="store_true",
                         help="read every byte and check each shard's SHA-256")
    inspect.add_argument("--plot", metavar="PNG", default=None,
                         help="also draw the class balance (empty/occupied per split, each "
                              "piece by colour) as a PNG")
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
    add_merge_verb(verbs)

    ps = verbs.add_parser(
        "piece-square", help="render the real piece-square set (160 photos, fine-tuning)",
        description="Render the supplement's piece-square protocol of one board: "
                    "img_C{c}_R{r}_r{k}.png for 8 column and 4 row shifts and 5 rotation steps, "
                    "with cameras.json and manifest.json, in a fixed domain outside the "
                    "synthetic training ranges. Resumable.")
    _add_real_set_options(ps)
    ps.set_defaults(func=_cmd_piece_square)

    game = verbs.add_parser(
        "game", help="render the game set G: every position of chosen games of a PGN file",
        description="Render every position (start and after each ply) of chosen games of a PGN "
                    "file as g{game}_p{ply:03d}.png, with positions.json, cameras.json and "
                    "manifest.json, in the same domain as piece-square. Resumable.")
    game.add_argument("--pgn", metavar="PATH", required=True, help="the PGN file")
    game.add_argument("--games", metavar="I,J", required=True,
                      help="game numbers, 1-based in file order (e.g. 1,2)")
    _add_real_set_options(game)
    game.set_defaults(func=_cmd_game)
