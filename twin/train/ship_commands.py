"""``twin models``: export trained classifiers as a shipped models folder, and show a card.

``twin models export --runs DIR --out DIR [--data DATASET] [--no-half]`` (see
:mod:`twin.train.export`); ``twin models info [--models DIR]`` prints the card of a models
folder (the shipped one by default) and checks every weights file against its SHA-256.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from twin.errors import TwinError

SHIPPED_HELP = "the package's own folder, twin/perception/weights"


def register(subparsers) -> None:
    """Add the ``models`` subcommand."""
    p = subparsers.add_parser(
        "models", help="the shipped classifiers: export trained ones, show their model card",
        description="Export the best checkpoints of a training folder as a models folder with "
        "its model card (the package ships one), or show a models folder's card.")
    verbs = p.add_subparsers(dest="verb", required=True, metavar="VERB")
    e = verbs.add_parser("export", help="write a models folder and its model card from twin "
                         "train runs")
    e.add_argument("--runs", required=True, metavar="DIR",
                   help="folder with the runs DIR/occupancy and DIR/piece (twin train --out)")
    e.add_argument("--out", required=True, metavar="DIR",
                   help=f"models folder to write; '--out shipped' is {SHIPPED_HELP}")
    e.add_argument("--data", metavar="DATASET", default=None,
                   help="twin datagen folder whose split is read whole for the card's figures")
    e.add_argument("--split", choices=("train", "val", "test"), default="test")
    e.add_argument("--max-boards", type=int, default=None, metavar="N")
    e.add_argument("--no-half", action="store_true",
                   help="keep float32 weights (default: float16 when it reads --data as well)")
    e.add_argument("--note", action="append", default=[], metavar="TEXT",
                   help="a line for the card's history (repeatable)")
    e.add_argument("--json", action="store_true", help="print the card as JSON")
    e.set_defaults(func=_cmd_export)
    i = verbs.add_parser("info", help="print a models folder's card; check its weights' hashes")
    i.add_argument("--models", default=None, metavar="DIR", help=f"default: {SHIPPED_HELP}")
    i.add_argument("--json", action="store_true")
    i.set_defaults(func=_cmd_info)


def _out_folder(text: str) -> Path:
    from twin.perception.shipped import SHIPPED_DIR

    return SHIPPED_DIR if text == "shipped" else Path(text)


def _cmd_export(args: argparse.Namespace) -> int:
    runs, out = Path(args.runs), _out_folder(args.out)
    if not runs.is_dir():
        raise TwinError(f"models export: --runs {runs}: no such folder")
    if args.data is not None and not (Path(args.data) / "manifest.json").is_file():
        raise TwinError(f"models export: --data {args.data} is no twin datagen folder "
                        f"(manifest.json is missing)")
    if args.max_boards is not None and args.max_boards < 1:
        raise TwinError(f"models export: --max-boards must be at least 1, got {args.max_boards}")
    from twin.perception.recognize import find_checkpoint
    from twin.perception.shipped import TASKS, read_card
    from twin.train.export import check_out_folder, export_models

    check_out_folder(runs, out)
    for task in TASKS:
        find_checkpoint(runs, task)  # named before any work
    previous = read_card(out) if (out / "card.json").is_file() else None
    card = export_models(runs, out, half=not args.no_half, data=args.data, split=args.split,
                         max_boards=args.max_boards, notes=args.note, previous_card=previous)
    if args.json:
        print(json.dumps(card, indent=2))
    else:
        print(f"models export: {out} ({card['weights']['occupancy']['dtype']} weights); "
              f"card in {out / 'MODEL_CARD.md'}")
    return 0


def _cmd_info(args: argparse.Namespace) -> int:
    from twin.files import sha256_file
    from twin.perception.shipped import read_card, resolve_models

    folder = resolve_models(args.models)
    card = read_card(folder)
    bad = [w["file"] for w in card["weights"].values()
           if not (folder / w["file"]).is_file() or sha256_file(folder / w["file"]) != w["sha256"]]
    if args.json:
        print(json.dumps({"folder": str(folder), "card": card, "weights_ok": not bad}, indent=2))
    else:
        print((folder / "MODEL_CARD.md").read_text() if (folder / "MODEL_CARD.md").is_file()
              else json.dumps(card, indent=2))
    if bad:
        raise TwinError(f"models info: {', '.join(bad)} in {folder} differ from the card's SHA-256")
    return 0
