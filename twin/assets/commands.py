"""``twin assets info`` and ``twin assets fetch-panda``: the generated assets and the Panda model."""

from __future__ import annotations

import argparse
import json

from twin.arguments import add_panda_argument


def _cmd_assets_info(args: argparse.Namespace) -> int:
    from twin.assets.info import assets_info

    info = assets_info()
    if args.json:
        print(json.dumps(info, indent=2))
    else:
        print(f"board {info['board']['size_m'] * 1000:.0f} mm, squares "
              f"{info['board']['square_m'] * 1000:.0f} mm, markers {info['markers']['ids']} "
              f"({info['markers']['dictionary']}, {info['markers']['size_m'] * 1000:.0f} mm)")
        for name, piece in info["pieces"].items():
            print(f"{name:7s} height {piece['height_m'] * 1000:5.1f} mm  "
                  f"base {piece['base_width_m'] * 1000:5.1f} mm  faces {piece['faces']}")
    return 0


def _cmd_assets_fetch(args: argparse.Namespace) -> int:
    from twin.assets.panda import panda_dir

    print(panda_dir(args.panda))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``assets`` subcommand and its ``info`` and ``fetch-panda`` verbs."""
    assets = sub.add_parser("assets", help="the generated assets and the Panda model")
    # type(assets): the command line's parser class, whose usage errors are one line
    assets_sub = assets.add_subparsers(dest="assets_command", required=True,
                                       parser_class=type(assets))
    info = assets_sub.add_parser("info", help="board, markers and measured piece dimensions")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.set_defaults(func=_cmd_assets_info)
    fetch = assets_sub.add_parser("fetch-panda", help="put the Panda model in the cache")
    add_panda_argument(fetch)
    fetch.set_defaults(func=_cmd_assets_fetch)
