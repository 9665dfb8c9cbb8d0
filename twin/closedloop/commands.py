"""``twin move`` and ``twin grasp-bench``: the robot acting on what it perceives.

``twin move --fen FEN --move UCI [--belief truth|localized] [--speed S] [--video MP4]
[--usd OUT.usd] [--json]`` builds the position's scene, makes the robot's belief (``localized``,
the default: the hover localization through the error model, :mod:`twin.closedloop.belief`;
``truth``: the oracle), carries the move out from it (:func:`twin.robot.move.execute_move`),
optionally recorded as USD time samples (:mod:`twin.robot.usd_recorder`), and prints whether it
succeeded, its duration in simulated time, the grasps' outcomes (the *finger gap*,
``finger_gap_mm`` in the JSON), displaced pieces and the position after it (``fen_after``).
Exit status 0 on success, 1 when the move failed in physics.

``twin grasp-bench --pieces pawn,king --squares a1,a8,h1,h8 --shifts centre,halfway,edge
--directions left,right,up,down --trials N --seed S [--compensation X_MM,Y_MM] [--recentre
[--no-hand-eye-check]] [--resume] --out DIR [--json]`` runs the grasp benchmark (:mod:`twin.closedloop.bench`) and
writes ``trials.jsonl``, ``summary.json``, ``table.md``, ``chart.png`` and ``heatmap.png``
(``sweep.png`` with ``--sweep``) into DIR.

Every option is checked before any scene is built; a bad one is one ``twin: error:`` line.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from twin import config
from twin.arguments import add_panda_argument, check_writable_dir, non_negative_int, positive_int
from twin.errors import TwinError
from twin.robot.commands import (EXIT_FAILED, add_video_arguments, parse_speed, prepare_video,
                                 print_json, run_recorded, scene_config, video_size)

BELIEFS = ("localized", "truth")


def _error_model(text: str):
    """Return the error model an option names: ``fitted``, ``zero``, ``without:SOURCE`` or a JSON
    file of :meth:`~twin.closedloop.error_model.ErrorModel.to_dict`."""
    from twin.closedloop.error_model import ErrorModel, UnknownErrorSourceError

    if text == "fitted":
        return ErrorModel()
    if text == "zero":
        return ErrorModel.zero()
    if text.startswith("without:"):
        try:
            return ErrorModel().without(text.partition(":")[2])
        except UnknownErrorSourceError as exc:
            raise TwinError(f"--error-model: {exc}") from None
    try:
        with open(text) as fh:
            return ErrorModel.from_dict(json.load(fh))
    except FileNotFoundError:
        raise TwinError(f"--error-model: {text!r} is not fitted, zero, without:SOURCE or an "
                        "existing JSON file") from None
    except (OSError, ValueError, TypeError, KeyError) as exc:
        raise TwinError(f"--error-model: cannot read {text}: {exc}") from None


def _compensation(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 2 or not all(math.isfinite(v) for v in values):
        raise TwinError(f"--compensation must be X_MM,Y_MM (two numbers), got {text!r}")
    return values[0] * 1e-3, values[1] * 1e-3


def _names(text: str, option: str) -> list[str]:
    items = [t.strip() for t in text.split(",")]
    if not text.strip() or any(not t for t in items):
        raise TwinError(f"{option} needs a comma-separated list, got {text!r}")
    return items


def _shifts(text: str) -> list:
    out: list = []
    for item in _names(text, "--shifts"):
        if item in ("centre", "halfway", "edge"):
            out.append(item)
            continue
        try:
            value = float(item)
        except ValueError:
            raise TwinError(f"--shifts: {item!r} is not centre, halfway, edge or a number of "
                            "mm") from None
        if not (math.isfinite(value) and value >= 0):
            raise TwinError(f"--shifts: a shift must be a distance >= 0 mm, got {item!r}")
        out.append(value)
    return out


def _add_belief_arguments(parser: argparse.ArgumentParser, *, belief: bool) -> None:
    if belief:
        parser.add_argument("--belief", choices=BELIEFS, default="localized",
                            help="what the robot plans from: its own localization through the "
                                 "error model (localized, the real robot's situation; default) "
                                 "or the simulator's truth (truth, an oracle)")
    parser.add_argument("--error-model", default="fitted", metavar="MODEL",
                        help="fitted (the model fitted to the paper's Table 3, twin/config.py), "
                             "zero (a perfect robot), without:SOURCE (one source set to zero: "
                             "hand_eye_translation, hand_eye_rotation, intrinsics, "
                             "board_height, arm, image_noise) or a JSON file")
    cx, cy = (v * 1e3 for v in config.SYSTEM_ERROR_COMPENSATION)
    parser.add_argument("--compensation", default=f"{cx:g},{cy:g}", metavar="X_MM,Y_MM",
                        help=f"system-error compensation added to every target, world mm "
                             f"(default: the paper's {cx:g},{cy:g}; 0,0 for none)")
    parser.add_argument("--seed", type=non_negative_int, default=0,
                        help="seed of the error draws and the noise (default 0)")


# ------------------------------------------------------------------------------------------
# twin move
# ------------------------------------------------------------------------------------------
def _cmd_move(args: argparse.Namespace) -> int:
    from twin.core import movecode
    from twin.core.hop import require_legal
    from twin.robot.position_check import require_reachable
    from twin.scenes.placement import parse_fen

    speed = parse_speed(args.speed)
    size = video_size(args)
    board = parse_fen(args.fen)
    require_reachable(board)
    move = movecode.encode_uci(board, args.move).move  # parses and checks legality first
    require_legal(board, move)
    model = _error_model(args.error_model)
    compensation = _compensation(args.compensation)
    video = prepare_video(args.video, size)
    if args.usd:
        from twin.scenes.usd_output import check_usd_output

        check_usd_output(args.usd, package=True)

    from twin.robot import move as robot_move
    from twin.robot import runner as robot_runner
    from twin.scenes import builder

    scene = builder.build_scene(scene_config(board.fen(), args, size if video else None))
    runner = robot_runner.MotionRunner(scene, speed=speed)
    world = None
    if args.belief == "localized":
        world = _localized_world(runner, model, compensation, args.seed)
    from twin.robot.usd_recorder import recorded

    report = run_recorded(runner, video, size, recorded(
        runner, args.usd, lambda: robot_move.execute_move(runner, board, move, world=world)))
    if args.json:
        print_json(report, video, args.usd)
    else:
        _print_move(report, video)
        if args.usd:
            print(f"  usd: {args.usd}")
    return 0 if report.success else EXIT_FAILED


def _localized_world(runner, model, compensation, seed: int):
    """Localize the board as the robot does; set the arm's positioning error; return the belief."""
    import numpy as np

    from twin.closedloop.belief import HoverCapture, localized_world
    from twin.scenes.render import SceneRenderer

    rng = np.random.default_rng(seed)
    with SceneRenderer(runner.scene) as renderer:
        capture = HoverCapture.take(runner.scene, renderer)
    draw = model.draw(rng, capture.T_world_cam[:3, :3])
    world, _ = localized_world(runner.scene, capture, draw, rng, compensation)
    runner.arm_error = np.asarray(draw.arm_board, dtype=float)
    return world


def _print_move(report, video: str | None) -> None:
    from twin.robot.move import summary

    print(summary(report) + f" (planned from the {report.belief} belief)")
    for step in report.steps:
        grasp = step.grasp
        outcome = ("grasp ok" if grasp and grasp.success
                   else f"grasp failed: {grasp.reason}" if grasp else "no grasp")
        gap = f", finger gap {grasp.finger_gap * 1000:.1f} mm" if grasp else ""
        print(f"  {step.step} as {step.executed_as}: {step.duration:.2f} s, {outcome}{gap}")
    if report.verification and report.verification.displaced_mm:
        moved = ", ".join(f"{k} {v:.1f} mm" for k, v in report.verification.displaced_mm.items())
        print(f"  displaced: {moved}")
    if report.fen_after:
        print(f"  position after: {report.fen_after}")
    if video:
        print(f"  video: {video}")


# ------------------------------------------------------------------------------------------
# twin grasp-bench
# ------------------------------------------------------------------------------------------
def bench_settings(args: argparse.Namespace):
    """Return the benchmark's settings from the options, every one checked (no scene built)."""
    from twin.closedloop.bench import BenchSettings

    if args.sweep is not None and not (math.isfinite(args.sweep) and args.sweep > 0):
        raise TwinError(f"--sweep needs a step > 0 mm, got {args.sweep:g}")
    if args.no_hand_eye_check and not args.recentre:
        raise TwinError("--no-hand-eye-check needs --recentre: the check is made on the look's "
                        "image")
    settings = BenchSettings(
        pieces=_names(args.pieces, "--pieces"), squares=_names(args.squares, "--squares"),
        shifts=_shifts(args.shifts), directions=_names(args.directions, "--directions"),
        trials=args.trials, seed=args.seed, compensation=_compensation(args.compensation),
        recentre=args.recentre, hand_eye_check=not args.no_hand_eye_check, belief=args.belief,
        error_model=_error_model(args.error_model),
        speed=parse_speed(args.speed), sweep_step_mm=args.sweep)
    settings.conditions()  # unknown pieces, squares, directions, off-board shifts: one line
    return settings


def _cmd_grasp_bench(args: argparse.Namespace) -> int:
    from twin.closedloop.bench import run_bench
    from twin.closedloop.report import markdown_table, write_report

    settings = bench_settings(args)
    check_writable_dir(args.out)
    bar = None
    if not args.json and sys.stderr.isatty() or args.progress:
        from tqdm import tqdm

        bar = tqdm(unit="trial", desc="grasp-bench", file=sys.stderr)

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.total, bar.n = total, done
            bar.refresh()

    try:
        summary = run_bench(settings, args.out, resume=args.resume, workers=args.workers,
                            panda_path=args.panda, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    write_report(summary, args.out, sweep=settings.sweep_step_mm is not None)
    if args.json:
        print(json.dumps({k: summary[k] for k in ("trials", "conditions", "table", "trial_rate",
                                                  "failures", "wall_s_per_trial",
                                                  "look_s_per_trial")}, indent=1))
    else:
        print(markdown_table(summary), end="")
        print(f"{len(summary['trials'])} trials, {100 * summary['trial_rate']:.1f} % correct, "
              f"{summary['wall_s_per_trial']:.2f} s wall per trial; report in {args.out}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``move`` and ``grasp-bench`` subcommands."""
    move = subparsers.add_parser("move", help="carry out one chess move with the simulated robot")
    move.add_argument("--fen", default="startpos",
                      help="the position, a FEN or 'startpos'; it must be one a game can reach "
                           "(python-chess's Board.status() valid: one king a side, the side "
                           "not to move not in check, no pawn on the first or last rank...)")
    move.add_argument("--move", required=True, help="the move in UCI, e.g. e2e4 or e7e8q")
    move.add_argument("--speed", default=str(config.SPEED_SCALE),
                      help=f"speed scale of the joint limits in (0, 1] (default: the real "
                           f"robot's {config.SPEED_SCALE})")
    _add_belief_arguments(move, belief=True)
    add_video_arguments(move)
    move.add_argument("--usd", metavar="OUT.usd", default=None,
                      help="write the scene with the move as USD time samples (every moving "
                           "body's pose, 25 a simulated second, beside the video's frames if "
                           "--video too; .usd, .usda, .usdc or .usdz; docs/usd.md)")
    move.add_argument("--json", action="store_true", help="print the full report as JSON")
    add_panda_argument(move)
    move.set_defaults(func=_cmd_move)

    bench = subparsers.add_parser(
        "grasp-bench", help="measure grasp success against the pieces' offsets from their "
                            "square centres (the paper's Table 3), in physics")
    bench.add_argument("--pieces", default=",".join(config.GRASP_PIECES),
                       help="comma-separated piece names (default: pawn,king)")
    bench.add_argument("--squares", default=",".join(config.GRASP_SQUARES),
                       help="comma-separated squares (default: a1,a8,h1,h8)")
    bench.add_argument("--shifts", default=",".join(config.GRASP_SHIFTS),
                       help="centre, halfway (midway between centre and edge), edge (base "
                            "tangent to the square's edge) or numbers in mm (default: "
                            "centre,halfway,edge)")
    bench.add_argument("--directions", default=",".join(config.GRASP_DIRECTIONS),
                       help="left, right, up (+y, away from the robot), down (default: all)")
    bench.add_argument("--trials", type=positive_int, default=config.GRASP_TRIALS,
                       help=f"trials per condition (default {config.GRASP_TRIALS})")
    bench.add_argument("--recentre", action="store_true",
                       help="look at the piece with the hand camera before descending and "
                            "correct the grasp point; the same image checks the calibration on "
                            "the gripper and recalibrates the belief (which then adds no "
                            "compensation)")
    bench.add_argument("--no-hand-eye-check", action="store_true",
                       help="with --recentre: look at the piece only, through the calibration "
                            "as it is (the compensation stays)")
    bench.add_argument("--sweep", type=float, default=None, metavar="STEP_MM",
                       help="sweep mode: shifts from 0 to each piece's edge in steps of STEP_MM "
                            "(replaces --shifts) and a success-against-shift plot")
    bench.add_argument("--speed", default="1.0",
                       help="speed scale of the joint limits in (0, 1] (default 1.0: the grasp "
                            "is quasi-static, the speed only shortens the transits)")
    bench.add_argument("--workers", type=positive_int, default=1,
                       help="worker processes, one condition each at a time (default 1)")
    _add_belief_arguments(bench, belief=True)
    bench.add_argument("--out", required=True, metavar="DIR", help="output folder")
    bench.add_argument("--resume", action="store_true",
                       help="continue a run in --out: its finished conditions are kept")
    bench.add_argument("--progress", action="store_true",
                       help="show the progress bar even when stderr is not a terminal")
    bench.add_argument("--json", action="store_true",
                       help="print the summary as JSON: every trial and the rate per condition")
    add_panda_argument(bench)
    bench.set_defaults(func=_cmd_grasp_bench)
