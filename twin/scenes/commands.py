"""``twin render`` and ``twin scene``: a position's scene, rendered to PNG or written as MJCF or
USD (:mod:`twin.scenes.usd`).

``render`` and ``scene`` draw any placement a FEN describes (it need not be reachable in a game).
The arguments are checked before any work: the view, the image size (positive, and at most what
the renderer can draw: :func:`twin.scenes.render.check_image_size` names the GL driver's limit)
and every output path; only then is the scene built.
"""

from __future__ import annotations

import argparse

from twin.arguments import add_panda_argument, check_writable, check_writable_dir, write_json
from twin.errors import TwinError

#: What ``render`` and ``scene`` draw, said in their ``--help``.
ANY_PLACEMENT = ("It draws any placement a FEN describes: the position need not be reachable in "
                 "a game (two white kings, the side not to move in check and the like are drawn "
                 "as given).")


def _cmd_render(args: argparse.Namespace) -> int:
    from twin.kinematics.views import ROBOT_VIEWS
    from twin.scenes import views
    from twin.scenes.builder import DEFAULT_OFFSCREEN, SceneConfig, build_scene
    from twin.scenes.render import SceneRenderer, camera_record, check_image_size, write_png

    if args.view not in views.VIEWS:
        raise TwinError(f"unknown view {args.view!r}: choose one of {', '.join(views.VIEWS)}")
    check_image_size(args.width, args.height)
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
    from twin.scenes.errors import UsdError
    from twin.scenes.usd_output import check_usd_output, check_usdz_output

    if not (args.out or args.usd or args.usdz):
        raise UsdError("scene needs an output: --out DIR (MJCF), --usd FILE or --usdz FILE")
    if args.out:
        check_writable_dir(args.out)
    if args.usd:
        check_usd_output(args.usd)
    if args.usdz:
        check_usdz_output(args.usdz)
    from twin.scenes.builder import SceneConfig, build_scene

    scene = build_scene(SceneConfig(fen=args.fen, seed=args.seed, panda_path=args.panda))
    if args.out:
        from twin.scenes.export import export_scene

        print(export_scene(scene, args.out))
    if args.usd or args.usdz:
        from twin.scenes.usd import write_scene_usd

        for path in (args.usd, args.usdz):
            if path:
                print(write_scene_usd(scene, path))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``render`` and ``scene`` subcommands."""
    render = sub.add_parser("render", help="build a position's scene and render one view to PNG",
                            description="Build a position's scene and render one view to PNG. "
                                        + ANY_PLACEMENT)
    render.add_argument("--fen", default="startpos",
                        help="a FEN, or 'startpos' (any placement; need not be reachable)")
    render.add_argument("--view", default="ready",
                        help="ready, hover, side_left, side_right, hand or overview")
    render.add_argument("--width", type=int, default=960,
                        help="image width in px (default 960; at most the GL driver's largest "
                             "renderbuffer, e.g. 16384 with Mesa)")
    render.add_argument("--height", type=int, default=540, help="image height in px (default 540)")
    render.add_argument("--out", required=True, help="PNG file to write")
    render.add_argument("--seed", type=int, default=None,
                        help="jitter pieces within their squares with this seed")
    render.add_argument("--camera-out", metavar="JSON", default=None,
                        help="also write the view's intrinsics and extrinsics as JSON")
    add_panda_argument(render)
    render.set_defaults(func=_cmd_render)

    scene = sub.add_parser("scene", help="write a position's scene as MJCF and/or USD",
                           description="Write a position's scene as a standalone MJCF folder "
                                       "(--out), a USD layer (--usd) or a USD package (--usdz); "
                                       "at least one. " + ANY_PLACEMENT)
    scene.add_argument("--fen", default="startpos",
                       help="a FEN, or 'startpos' (any placement; need not be reachable)")
    scene.add_argument("--out", default=None, metavar="DIR",
                       help="folder to write scene.xml and assets/ into")
    scene.add_argument("--usd", default=None, metavar="OUT.usd",
                       help="write the scene as a USD layer (.usd, .usda or .usdc; Z up, metres), "
                            "its textures in OUT_textures/ beside it (docs/usd.md)")
    scene.add_argument("--usdz", default=None, metavar="OUT.usdz",
                       help="write the scene as a USD package: one zip with the textures inside")
    scene.add_argument("--seed", type=int, default=None)
    add_panda_argument(scene)
    scene.set_defaults(func=_cmd_scene)
