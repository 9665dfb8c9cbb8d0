"""``twin render`` and ``twin scene``: a position's scene, rendered to PNG or written as MJCF.

``render`` and ``scene`` draw any placement a FEN describes (it need not be reachable in a game).
MuJoCo and the scene are imported inside the commands, after the arguments are checked.
"""

from __future__ import annotations

import argparse

from twin.arguments import add_panda_argument, check_writable, write_json
from twin.errors import TwinError


def _cmd_render(args: argparse.Namespace) -> int:
    from twin.kinematics.views import ROBOT_VIEWS
    from twin.scenes import views
    from twin.scenes.builder import DEFAULT_OFFSCREEN, SceneConfig, build_scene
    from twin.scenes.render import SceneRenderer, camera_record, write_png

    if args.view not in views.VIEWS:
        raise TwinError(f"unknown view {args.view!r}: choose one of {', '.join(views.VIEWS)}")
    if args.width <= 0 or args.height <= 0:
        raise TwinError(f"image size must be positive, got {args.width}x{args.height}")
    check_writable(args.out)
    if args.camera_out:
        check_writable(args.camera_out)
    offscreen = (max(args.width, DEFAULT_OFFSCREEN[0]), max(args.height, DEFAULT_OFFSCREEN[1]))
    # In a robot view the arm stands in that view's pose, as the real robot does to take it.
    arm_pose = args.view if args.view in ROBOT_VIEWS else "ready"
    scene = build_scene(SceneConfig(fen=args.fen, seed=args.seed, panda_path=args.panda,
                                    offscreen=offscreen, arm_pose=arm_pose))
    with SceneRenderer(scene) as renderer:
        image = renderer.render(args.view, args.width, args.height)
    out = write_png(args.out, image)
    print(out)
    if args.camera_out:
        write_json(args.camera_out, camera_record(scene, args.view, args.width, args.height))
        print(args.camera_out)
    return 0


def _cmd_scene(args: argparse.Namespace) -> int:
    from twin.scenes.builder import SceneConfig, build_scene
    from twin.scenes.export import export_scene

    scene = build_scene(SceneConfig(fen=args.fen, seed=args.seed, panda_path=args.panda))
    print(export_scene(scene, args.out))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``render`` and ``scene`` subcommands."""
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
