"""The ``twin`` command line: one subcommand per job.

Every error a user can cause is a :class:`twin.errors.TwinError`; it is printed on one line,
``twin: error: ...``, and the command exits with status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from collections.abc import Callable, Sequence

from twin.errors import TwinError

#: Exit status of a command that failed on bad input.
EXIT_ERROR = 2
#: Modules that add subcommands of their own: each has ``register(subparsers)``, which adds its
#: parsers with ``set_defaults(func=...)``; a func takes the parsed args and returns the exit
#: status. They must import MuJoCo, torch and the like lazily, inside their funcs.
SUBCOMMAND_MODULES = (
    "twin.perception.commands",
    "twin.robot.commands",
    "twin.datagen.commands",
    "twin.train.commands",
)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line, like every other error."""

    def error(self, message: str):  # noqa: D401 - argparse's signature
        sub = self.prog.partition(" ")[2]
        raise TwinError(f"{sub}: {message}" if sub else message)


def positive_int(text: str) -> int:
    """argparse type: a whole number of at least 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def add_panda_argument(parser: argparse.ArgumentParser) -> None:
    """Add the ``--panda DIR`` option that every scene-building subcommand takes."""
    parser.add_argument("--panda", metavar="DIR", default=None,
                        help="a Menagerie franka_emika_panda folder (default: cache / registry)")


def _cmd_render(args: argparse.Namespace) -> int:
    from twin.scenes import views
    from twin.scenes.builder import DEFAULT_OFFSCREEN, SceneConfig, build_scene
    from twin.scenes.render import SceneRenderer, write_png

    if args.view not in views.VIEWS:
        raise TwinError(f"unknown view {args.view!r}: choose one of {', '.join(views.VIEWS)}")
    if args.width <= 0 or args.height <= 0:
        raise TwinError(f"image size must be positive, got {args.width}x{args.height}")
    _check_writable(args.out)
    if args.camera_out:
        _check_writable(args.camera_out)
    offscreen = (max(args.width, DEFAULT_OFFSCREEN[0]), max(args.height, DEFAULT_OFFSCREEN[1]))
    # In a robot view the arm stands in that view's pose, as the real robot does to take it.
    arm_pose = args.view if args.view in views.ROBOT_VIEWS else "ready"
    scene = build_scene(SceneConfig(fen=args.fen, seed=args.seed, panda_path=args.panda,
                                    offscreen=offscreen, arm_pose=arm_pose))
    with SceneRenderer(scene) as renderer:
        image = renderer.render(args.view, args.width, args.height)
    out = write_png(args.out, image)
    print(out)
    if args.camera_out:
        from twin.scenes.render import camera_record

        _write_json(args.camera_out, camera_record(scene, args.view, args.width, args.height))
        print(args.camera_out)
    return 0


def _write_json(path: str, record: dict) -> None:
    from pathlib import Path

    from twin.errors import OutputError

    out = Path(path)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(record, indent=2) + "\n")
    except OSError as exc:
        raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None


def _check_writable(path: str) -> None:
    """Fail before the expensive work if an output file cannot be created."""
    import os
    from pathlib import Path

    from twin.errors import OutputError

    out = Path(path)
    parent = out.parent if str(out.parent) else Path(".")
    existing = parent
    while not existing.exists():
        existing = existing.parent
    if out.is_dir():
        raise OutputError(f"cannot write {out}: it is a directory")
    if not existing.is_dir() or not os.access(existing, os.W_OK):
        raise OutputError(f"cannot write {out}: {existing} is not a writable directory")


def _cmd_scene(args: argparse.Namespace) -> int:
    from twin.scenes.builder import SceneConfig, build_scene, export_scene

    scene = build_scene(SceneConfig(fen=args.fen, seed=args.seed, panda_path=args.panda))
    print(export_scene(scene, args.out))
    return 0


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


def build_parser() -> argparse.ArgumentParser:
    """Return the parser of the ``twin`` command."""
    parser = _Parser(prog="twin", description="chess-twin: a MuJoCo twin of the OpenChessRobot")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    render = sub.add_parser("render", help="build a position's scene and render one view to PNG")
    render.add_argument("--fen", default="startpos", help="a FEN, or 'startpos'")
    render.add_argument("--view", default="ready",
                        help="ready, hover, side_left, side_right, hand or overview")
    render.add_argument("--width", type=int, default=960)
    render.add_argument("--height", type=int, default=540)
    render.add_argument("--out", required=True, help="PNG file to write")
    render.add_argument("--seed", type=int, default=None,
                        help="jitter pieces within their squares with this seed")
    render.add_argument("--camera-out", metavar="JSON", default=None,
                        help="also write the view's intrinsics and extrinsics as JSON")
    add_panda_argument(render)
    render.set_defaults(func=_cmd_render)

    scene = sub.add_parser("scene", help="write a position's scene as a standalone MJCF folder")
    scene.add_argument("--fen", default="startpos", help="a FEN, or 'startpos'")
    scene.add_argument("--out", required=True, help="folder to write scene.xml and assets/ into")
    scene.add_argument("--seed", type=int, default=None)
    add_panda_argument(scene)
    scene.set_defaults(func=_cmd_scene)

    assets = sub.add_parser("assets", help="the generated assets and the Panda model")
    assets_sub = assets.add_subparsers(dest="assets_command", required=True, parser_class=_Parser)
    info = assets_sub.add_parser("info", help="board, markers and measured piece dimensions")
    info.add_argument("--json", action="store_true", help="print JSON")
    info.set_defaults(func=_cmd_assets_info)
    fetch = assets_sub.add_parser("fetch-panda", help="put the Panda model in the cache")
    add_panda_argument(fetch)
    fetch.set_defaults(func=_cmd_assets_fetch)

    for module_name in SUBCOMMAND_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name is None or not (module_name + ".").startswith(exc.name + "."):
                raise  # a missing dependency inside the module, not a missing module
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        func: Callable[[argparse.Namespace], int] = args.func
        return func(args)
    except TwinError as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"twin: error: {message}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("twin: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
