"""``twin play``: a game between the simulated robot and the simulated human, in physics.

``twin play [--white robot|human] [--black robot|human] [--engine PATH] [--depth D]
[--human-elo E] [--replay PGN [--game N]] [--plies N] [--perception models|oracle
[--models DIR]] [--fen FEN]
[--seed S] [--video MP4] --out DIR [--resume] [--json]`` plays the game with
:func:`twin.game.loop.play` and writes ``game.pgn``, ``log.jsonl``, ``summary.json``,
``explanations.txt`` and ``timing.png`` into DIR (docs/game.md). Every option is checked before
the scene is built, and a missing engine is found before too; a bad one is one
``twin: error:`` line (exit status 2). A game that halted (the robot could not explain what it
saw, or a move failed in physics) exits with status 1 and says why.

``--perception models`` (the default) reads the board through the robot's camera and the
trained classifiers (:mod:`twin.game.sight`): those shipped with the package, or ``--models
DIR``; ``oracle`` reads the simulator's truth (fast runs and tests), checked all the same.
"""

from __future__ import annotations

import argparse
import json

from twin import config
from twin.arguments import add_panda_argument, check_writable_dir, non_negative_int, positive_int
from twin.errors import TwinError

EXIT_HALTED = 1
PERCEPTION_CHOICES = ("oracle", "models")


def _size(text: str | None) -> tuple[int, int] | None:
    """Parse ``--capture-size WxH`` (at least 64 pixels a side)."""
    if text is None:
        return None
    width, _, height = text.lower().partition("x")
    if not (width.strip().isdigit() and height.strip().isdigit()) \
            or min(int(width), int(height)) < 64:
        raise TwinError(f"--capture-size must be WIDTHxHEIGHT, 64 pixels a side at least, "
                        f"got {text!r}")
    return int(width), int(height)


def settings_from(args: argparse.Namespace):
    """Return the game's settings from the options, every one checked (no scene built)."""
    from twin.game.loop import GameSettings
    from twin.robot.commands import parse_speed

    settings = GameSettings(
        white=args.white, black=args.black, fen=args.fen, engine=args.engine, depth=args.depth,
        human_elo=args.human_elo, human_depth=args.human_depth, replay=args.replay,
        game=args.game, plies=args.plies, perception=args.perception, models=args.models,
        capture_size=_size(args.capture_size), seed=args.seed,
        belief=args.belief, hand_eye_check=args.hand_eye_check, speed=parse_speed(args.speed),
        gestures=not args.no_gestures,
        speak=args.speak,
        video=args.video, llm_endpoint=args.llm_endpoint, llm_key=args.llm_key,
        llm_model=args.llm_model, panda=args.panda)
    settings.check()
    if args.fen != "startpos":
        from twin.robot.position_check import require_reachable
        from twin.scenes.placement import parse_fen

        require_reachable(parse_fen(args.fen))
    else:
        settings.fen = "startpos"
    return settings


def _cmd_play(args: argparse.Namespace) -> int:
    from twin.game.engine import find_engine

    settings = settings_from(args)
    find_engine(settings.engine)
    check_writable_dir(args.out)
    if args.video:
        from twin.robot.commands import prepare_video
        from twin.robot.video import VIDEO_SIZE

        prepare_video(args.video, VIDEO_SIZE)
    from twin.game.loop import play

    summary = play(settings, args.out, resume=args.resume)
    if args.json:
        print(json.dumps(summary, indent=1))
    else:
        print(f"{summary['plies']} plies, result {summary['result']}; "
              f"{summary['robot_moves']} robot moves ({summary['captures']} captures, "
              f"{summary['hops']} hops, {summary['castling']} castling, {summary['slides']} "
              f"slides), {summary['undetected_perception_errors']} undetected perception "
              f"errors; {summary['wall_s_per_ply']} s wall per ply; records in {args.out}")
        if summary["halted"]:
            print(f"halted: {summary['halted']}")
    return EXIT_HALTED if summary["halted"] else 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``play`` subcommand."""
    play = subparsers.add_parser(
        "play", help="play a game: the simulated robot against the simulated human, in physics")
    play.add_argument("--white", default="robot", help="robot or human (default robot)")
    play.add_argument("--black", default="human", help="robot or human (default human)")
    play.add_argument("--engine", metavar="PATH", default=None,
                      help="the UCI engine (default: stockfish on PATH or in /usr/games)")
    play.add_argument("--depth", type=positive_int, default=None,
                      help=f"the robot's search depth (default {config.ENGINE_DEPTH}, the "
                           "paper's game)")
    play.add_argument("--human-elo", type=positive_int, default=config.HUMAN_ELO,
                      metavar="E", help=f"the simulated human's strength, Stockfish's UCI_Elo "
                                        f"(default {config.HUMAN_ELO})")
    play.add_argument("--human-depth", type=positive_int, default=None,
                      help="the human engine's depth (default: 0.05 s a move)")
    play.add_argument("--replay", metavar="PGN", default=None,
                      help="the human replays its side of a game of this PGN file (while the "
                           "game allows; then the --human-elo engine plays on)")
    play.add_argument("--game", type=positive_int, default=None, metavar="N",
                      help="which game of --replay (1-based, default 1)")
    play.add_argument("--plies", type=positive_int, default=None,
                      help="stop after this many plies in all (default: play to the end)")
    play.add_argument("--perception", choices=PERCEPTION_CHOICES, default="models",
                      help="how the robot reads the board: models (the default: its hand "
                           "camera's captures through the sensor model and the classifiers) or "
                           "oracle (the simulator's truth, checked all the same; for fast runs "
                           "and tests)")
    play.add_argument("--models", metavar="DIR", default=None,
                      help="the classifiers of --perception models: DIR/occupancy and "
                           "DIR/piece checkpoints (twin train's output; default: the "
                           "classifiers shipped with the package)")
    play.add_argument("--capture-size", metavar="WxH", default=None,
                      help="size of the captures of --perception models (default: the ZED2's "
                           "1920x1080)")
    play.add_argument("--fen", default="startpos",
                      help="start from this position (a FEN a game can reach; default startpos)")
    play.add_argument("--belief", choices=("localized", "truth"), default="localized",
                      help="what the robot's motion plans from: its own localization of the "
                           "board (default) or the truth (an oracle, for fast tests)")
    play.add_argument("--hand-eye-check", action="store_true",
                      help="with the localized belief: check the calibration on the gripper in "
                           "a hand-camera depth image at the hover pose and recalibrate the "
                           "belief (no compensation added; docs/grasping.md)")
    play.add_argument("--speed", default=str(config.SPEED_SCALE),
                      help=f"speed scale of the joint limits in (0, 1] (default: the real "
                           f"robot's {config.SPEED_SCALE})")
    play.add_argument("--no-gestures", action="store_true",
                      help="do not gesture after the human's moves")
    play.add_argument("--speak", action="store_true",
                      help="speak each explanation, a WAV file per sentence in OUT/speech "
                           "(espeak-ng, when installed; else the text only, and a note)")
    play.add_argument("--seed", type=non_negative_int, default=0,
                      help="seed of the human's imprecision and the localization (default 0)")
    play.add_argument("--video", metavar="MP4", default=None,
                      help="film the whole game from the overview camera (slow on a CPU)")
    play.add_argument("--llm-endpoint", metavar="URL", default=None,
                      help="an OpenAI-compatible endpoint for the explanations (with --llm-key; "
                           "default: the offline explainer)")
    play.add_argument("--llm-key", metavar="KEY", default=None, help="its API key")
    play.add_argument("--llm-model", default=None,
                      help="its model (default: the paper's gpt-4-0613)")
    play.add_argument("--out", required=True, metavar="DIR", help="output folder")
    play.add_argument("--resume", action="store_true",
                      help="continue the killed game in --out from its last completed ply")
    play.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_panda_argument(play)
    play.set_defaults(func=_cmd_play)
