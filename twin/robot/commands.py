"""The ``twin gesture`` subcommand, and the option helpers ``twin move`` shares with it.

``twin gesture nod|shake|look|away [--speed S] [--video MP4 [--video-size WxH]] [--json]``
performs a gesture from the start pose. ``twin move`` plans from the robot's belief, which
perception makes, so it lives a floor higher (:mod:`twin.closedloop.commands`); it uses the
speed, video and report helpers here.

Every option is checked before a scene is built: the speed, the video's size, path and
writer, the FEN; a bad one is one ``twin: error:`` line (exit status 2). MuJoCo and the rest
are imported after these checks.
"""

from __future__ import annotations

import argparse
import json

from twin import config
from twin.arguments import add_panda_argument
from twin.errors import TwinError

#: Exit status of a move or gesture that ran but failed in physics.
EXIT_FAILED = 1
#: What ``--video``'s help says of its cost, for ``twin move --move g1f3`` with software
#: rendering: about 7x on a quiet two-core machine (the figure issue 16 measured), 17x (wall)
#: measured on two busy cores. It hardly depends on the clip's size: the cost is the scene's
#: geometry, not its pixels.
VIDEO_COST = ("rendering it costs several times the simulation's own time with software "
              "rendering on a CPU (about 7x on a quiet 2-core machine, 17x on a busy one)")


def parse_speed(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise TwinError(f"--speed must be a number in (0, 1], got {text!r}") from None
    if not 0.0 < value <= 1.0:
        raise TwinError(f"--speed must be in (0, 1], got {value:g}")
    return value


def video_size(args: argparse.Namespace) -> tuple[int, int]:
    """Return the clip's size: ``--video-size`` (which needs ``--video``) or the default."""
    from twin.robot.video import VIDEO_SIZE, VideoOptionError, parse_video_size

    if args.video_size is None:
        return VIDEO_SIZE
    if args.video is None:
        raise VideoOptionError("--video-size needs --video (the clip it sizes)")
    return parse_video_size(args.video_size)


def prepare_video(path: str | None, size: tuple[int, int]) -> str | None:
    """Check a clip's writer, path and size before any work; return the path (None: none)."""
    if path is None:
        return None
    from twin.robot.video import check_video_output

    check_video_output(path)
    from twin.scenes.render import check_image_size  # loads MuJoCo: after the cheap checks

    check_image_size(*size)
    return path


def scene_config(fen: str, args: argparse.Namespace, size: tuple[int, int] | None):
    """Return the scene's configuration, its off-screen buffer large enough for the clip."""
    from twin.scenes.builder import DEFAULT_OFFSCREEN, SceneConfig

    if size is None or (size[0] <= DEFAULT_OFFSCREEN[0] and size[1] <= DEFAULT_OFFSCREEN[1]):
        return SceneConfig(fen=fen, panda_path=args.panda)
    offscreen = (max(size[0], DEFAULT_OFFSCREEN[0]), max(size[1], DEFAULT_OFFSCREEN[1]))
    return SceneConfig(fen=fen, panda_path=args.panda, offscreen=offscreen)


def run_recorded(runner, video: str | None, size: tuple[int, int], action):
    """Run an action of the runner, filming the overview camera into ``video`` if given."""
    recorder = None
    if video:
        from twin.robot.video import VideoRecorder

        recorder = VideoRecorder(runner.scene, video, size=size)
        runner.executor.set_frame_callback(recorder.capture, recorder.fps)
    try:
        result = action()
    except BaseException:
        if recorder is not None:
            try:
                recorder.close()
            except TwinError:
                pass  # the first error is the one to report
        raise
    if recorder is not None:
        recorder.close()
    return result


def print_json(report, video: str | None, usd: str | None = None) -> None:
    """Print a report as JSON, with the video's and the USD recording's paths if written."""
    data = report.to_dict()
    if video:
        data["video"] = video
    if usd:
        data["usd"] = usd
    print(json.dumps(data, indent=2))


def _cmd_gesture(args: argparse.Namespace) -> int:
    from twin.robot.errors import UnknownGestureError
    from twin.robot.gestures import GESTURES
    from twin.scenes.placement import parse_fen

    if args.name not in GESTURES:
        raise UnknownGestureError(f"unknown gesture {args.name!r}: choose one of {', '.join(GESTURES)}")
    speed = parse_speed(args.speed)
    size = video_size(args)
    parse_fen(args.fen)
    video = prepare_video(args.video, size)

    from twin.robot.gestures import perform
    from twin.robot.runner import MotionRunner
    from twin.scenes.builder import build_scene

    scene = build_scene(scene_config(args.fen, args, size if video else None))
    runner = MotionRunner(scene, speed=speed)
    report = run_recorded(runner, video, size, lambda: perform(runner, args.name))
    if args.json:
        print_json(report, video)
    else:
        status = "ok" if report.success else "FAILED"
        print(f"{report.name} {status} in {report.duration:.2f} s sim (tracking error "
              f"{report.max_tracking_error * 1000:.1f} mrad)"
              + (f"; disturbed {', '.join(report.disturbed)}" if report.disturbed else ""))
        if video:
            print(f"  video: {video}")
    return 0 if report.success else EXIT_FAILED


def add_video_arguments(parser: argparse.ArgumentParser) -> None:
    from twin.robot.video import VIDEO_FPS, VIDEO_SIZE, VIDEO_SUFFIXES

    width, height = VIDEO_SIZE
    parser.add_argument("--video", metavar="MP4", default=None,
                        help=f"write a clip from the overview camera at {VIDEO_FPS} frames per "
                             f"simulated second ({', '.join(VIDEO_SUFFIXES)}; needs the video "
                             f"extra; checked writable before the simulation): {VIDEO_COST}")
    parser.add_argument("--video-size", metavar="WxH", default=None,
                        help=f"the clip's size in pixels, even sides (default: {width}x{height}); "
                             "with software rendering the cost hardly depends on it")


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``gesture`` subcommand (``move`` plans from a belief: :mod:`twin.closedloop`)."""
    gesture = subparsers.add_parser("gesture", help="perform a gesture: nod, shake, look or away")
    gesture.add_argument("name", help="nod, shake, look or away")
    gesture.add_argument("--fen", default="startpos",
                         help="the pieces on the board, a FEN or 'startpos' (any placement)")
    gesture.add_argument("--speed", default=str(config.SPEED_SCALE),
                         help="speed scale of the joint limits in (0, 1]")
    add_video_arguments(gesture)
    gesture.add_argument("--json", action="store_true", help="print the report as JSON")
    add_panda_argument(gesture)
    gesture.set_defaults(func=_cmd_gesture)
