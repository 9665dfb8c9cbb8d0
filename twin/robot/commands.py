"""The ``twin move`` and ``twin gesture`` subcommands: one move or gesture in physics, reported.

``twin move --fen FEN --move UCI [--speed S] [--video MP4] [--json]`` builds the position's
scene, carries the move out (:func:`twin.robot.move.execute_move`) and prints whether it
succeeded, its duration in simulated time, the grasps' outcomes and any displaced pieces; it
exits with 0 on success and 1 when the move failed in physics. ``twin gesture
nod|shake|look|away`` performs a gesture from the start pose. Heavy modules are imported inside
the commands.
"""

from __future__ import annotations

import argparse
import json

from twin import config
from twin.arguments import add_panda_argument, check_writable

#: Exit status of a move or gesture that ran but failed in physics.
EXIT_FAILED = 1


def _speed(text: str) -> float:
    from twin.errors import TwinError

    try:
        value = float(text)
    except ValueError:
        raise TwinError(f"--speed must be a number in (0, 1], got {text!r}") from None
    if not 0.0 < value <= 1.0:
        raise TwinError(f"--speed must be in (0, 1], got {value:g}")
    return value


def _prepare_video(path: str | None):
    if path is None:
        return None
    from twin.robot.video import check_video_support

    check_video_support()
    check_writable(path)
    return path


def _cmd_move(args: argparse.Namespace) -> int:
    from twin.core import movecode
    from twin.core.hop import require_legal
    from twin.robot.move import execute_move, summary
    from twin.robot.runner import MotionRunner
    from twin.scenes.builder import SceneConfig, build_scene
    from twin.scenes.placement import parse_fen

    speed = _speed(args.speed)
    video = _prepare_video(args.video)
    board = parse_fen(args.fen)
    move = movecode.encode_uci(board, args.move).move  # parses and checks legality first
    require_legal(board, move)
    scene = build_scene(SceneConfig(fen=board.fen(), panda_path=args.panda))
    runner = MotionRunner(scene, speed=speed)
    report = _run_recorded(runner, video, lambda: execute_move(runner, board, move))
    if args.json:
        _print_json(report, video)
    else:
        print(summary(report))
        for step in report.steps:
            grasp = step.grasp
            outcome = ("grasp ok" if grasp and grasp.success
                       else f"grasp failed: {grasp.reason}" if grasp else "no grasp")
            gap = f", finger gap {grasp.opening * 2000:.1f} mm" if grasp else ""
            print(f"  {step.step} as {step.executed_as}: {step.duration:.2f} s, {outcome}{gap}")
        if report.verification and report.verification.displaced_mm:
            moved = ", ".join(f"{k} {v:.1f} mm" for k, v in report.verification.displaced_mm.items())
            print(f"  displaced: {moved}")
        if video:
            print(f"  video: {video}")
    return 0 if report.success else EXIT_FAILED



def _run_recorded(runner, video: str | None, action):
    """Run an action of the runner, filming the overview camera into ``video`` if given."""
    recorder = None
    if video:
        from twin.robot.video import VideoRecorder

        recorder = VideoRecorder(runner.scene, video)
        runner.executor.set_frame_callback(recorder.capture, recorder.fps)
    try:
        return action()
    finally:
        if recorder is not None:
            recorder.close()


def _print_json(report, video: str | None) -> None:
    """Print a report as JSON, with the video's path if one was written."""
    data = report.to_dict()
    if video:
        data["video"] = video
    print(json.dumps(data, indent=2))


def _cmd_gesture(args: argparse.Namespace) -> int:
    from twin.robot.gestures import GESTURES, UnknownGestureError, perform
    from twin.robot.runner import MotionRunner
    from twin.scenes.builder import SceneConfig, build_scene

    if args.name not in GESTURES:
        raise UnknownGestureError(f"unknown gesture {args.name!r}: choose one of {', '.join(GESTURES)}")
    speed = _speed(args.speed)
    video = _prepare_video(args.video)
    scene = build_scene(SceneConfig(fen=args.fen, panda_path=args.panda))
    runner = MotionRunner(scene, speed=speed)
    report = _run_recorded(runner, video, lambda: perform(runner, args.name))
    if args.json:
        _print_json(report, video)
    else:
        status = "ok" if report.success else "FAILED"
        print(f"{report.name} {status} in {report.duration:.2f} s sim (tracking error "
              f"{report.max_tracking_error * 1000:.1f} mrad)"
              + (f"; disturbed {', '.join(report.disturbed)}" if report.disturbed else ""))
        if video:
            print(f"  video: {video}")
    return 0 if report.success else EXIT_FAILED


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``move`` and ``gesture`` subcommands."""
    move = subparsers.add_parser("move", help="carry out one chess move with the simulated robot")
    move.add_argument("--fen", default="startpos", help="the position, a FEN or 'startpos'")
    move.add_argument("--move", required=True, help="the move in UCI, e.g. e2e4 or e7e8q")
    move.add_argument("--speed", default=str(config.SPEED_SCALE),
                      help=f"speed scale of the joint limits in (0, 1] (default: the real "
                           f"robot's {config.SPEED_SCALE})")
    move.add_argument("--video", metavar="MP4", default=None,
                      help="write a clip from the overview camera (needs the video extra)")
    move.add_argument("--json", action="store_true", help="print the full report as JSON")
    add_panda_argument(move)
    move.set_defaults(func=_cmd_move)

    gesture = subparsers.add_parser("gesture", help="perform a gesture: nod, shake, look or away")
    gesture.add_argument("name", help="nod, shake, look or away")
    gesture.add_argument("--fen", default="startpos", help="the position on the board")
    gesture.add_argument("--speed", default=str(config.SPEED_SCALE),
                         help="speed scale of the joint limits in (0, 1]")
    gesture.add_argument("--video", metavar="MP4", default=None,
                         help="write a clip from the overview camera (needs the video extra)")
    gesture.add_argument("--json", action="store_true", help="print the report as JSON")
    add_panda_argument(gesture)
    gesture.set_defaults(func=_cmd_gesture)
