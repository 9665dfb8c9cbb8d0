"""The whole game: the board set up, the robot localizing it, then ply after ply until the end.

:func:`play` builds the position's scene (a resumed game: the position after its last logged
ply, every piece at its square's centre: the logged offsets are not replayed, since the robot
believes the centres anyway and the next human move draws new ones), lets the robot localize the
board from its hover captures as ``twin move --belief localized`` does (its belief,
:mod:`twin.closedloop.belief`; ``belief="truth"`` is the oracle, for fast tests), opens the
engines (the robot's; the simulated human's at its strength), and plays each ply with
:mod:`twin.game.turn`, writing each completed ply to the records (:mod:`twin.game.record`)
before the next begins. The game ends at checkmate, stalemate or a draw python-chess can
claim, after ``plies`` plies in all (resumed ones counted), or at a halt, whose reason the
summary gives as what the operator would be asked.

Every ply draws its imprecision from its own generator, seeded by (seed, ply): a resumed game
draws what the uninterrupted one would have drawn (the engines' own moves at a set strength are
Stockfish's choice and may differ).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import chess
import numpy as np

from twin import config
from twin.game.errors import GameError
from twin.game.record import TIMING, GameRecord, summarize, timing_chart

SIDES = ("robot", "human")
PERCEPTIONS = ("oracle", "models")
#: The folder of the spoken explanations (``--speak``), inside the game's.
SPEECH = "speech"


@dataclass
class GameSettings:
    """How a game is played (every field is one ``twin play`` option)."""

    white: str = "robot"
    black: str = "human"
    fen: str = chess.STARTING_FEN
    engine: str | None = None
    depth: int | None = None
    human_elo: int | None = config.HUMAN_ELO
    human_depth: int | None = None
    replay: str | None = None
    game: int | None = None
    plies: int | None = None
    perception: str = "models"
    models: str | None = None
    capture_size: tuple[int, int] | None = None
    seed: int = 0
    belief: str = "localized"
    hand_eye_check: bool = False
    speed: float = config.SPEED_SCALE
    gestures: bool = True
    speak: bool = False
    video: str | None = None
    llm_endpoint: str | None = None
    llm_key: str | None = None
    llm_model: str | None = None
    panda: str | None = None

    def check(self) -> None:
        """Raise :class:`GameError` for settings no game can be played with."""
        for name in ("white", "black"):
            if getattr(self, name) not in SIDES:
                raise GameError(f"--{name} must be robot or human, got {getattr(self, name)!r}")
        if self.white == self.black == "human":
            raise GameError("--white and --black are both human: the robot must play a side")
        if self.game is not None and self.replay is None:
            raise GameError("--game needs --replay (the PGN file it numbers a game of)")
        if self.replay is not None and "human" not in (self.white, self.black):
            raise GameError("--replay needs a human side to replay the game's moves")
        if bool(self.llm_endpoint) != bool(self.llm_key):
            raise GameError("--llm-endpoint and --llm-key go together")
        if self.hand_eye_check and self.belief != "localized":
            raise GameError("--hand-eye-check needs --belief localized: the oracle has no "
                            "calibration to check")
        if self.perception not in PERCEPTIONS:
            raise GameError(f"--perception must be one of {', '.join(PERCEPTIONS)}, "
                            f"got {self.perception!r}")
        if self.perception == "models":
            from twin.perception.recognize import find_checkpoint
            from twin.perception.shipped import resolve_models

            folder = resolve_models(self.models)  # None: the shipped classifiers
            for task in ("occupancy", "piece"):
                find_checkpoint(folder, task)
        elif self.models is not None:
            raise GameError("--models belongs to --perception models")

    def record_dict(self) -> dict:
        """The settings as saved in the game's folder (the key left out)."""
        data = asdict(self)
        data.pop("llm_key")
        return data

    def side(self, color: chess.Color) -> str:
        return self.white if color == chess.WHITE else self.black


def _board(settings: GameSettings, records: list[dict]) -> chess.Board:
    from twin.robot.position_check import require_reachable
    from twin.scenes.placement import parse_fen

    board = parse_fen(settings.fen)
    require_reachable(board)
    for record in records:
        board.push_uci(record["move"]["uci"])
    return board


def _belief(runner, seed: int, belief: str, hand_eye_check: bool = False):
    """The robot's belief and its look at a piece (:class:`twin.game.recovery.HandLook`).

    ``localized``: the board localized from the hover captures through the fitted error model,
    one draw for the game (its calibration); the look goes through the same draw. With
    ``hand_eye_check`` the robot then checks that calibration on its gripper in a depth image at
    the hover pose and recalibrates its belief (no compensation added; its looks check it
    again, :mod:`twin.closedloop.finger_check`). ``truth``: the oracle's belief, and a look
    without errors.
    """
    from twin.closedloop.belief import HoverCapture, hover_hand_eye, localized_world
    from twin.closedloop.error_model import ErrorModel
    from twin.closedloop.finger_check import GripperModel, recalibrated
    from twin.game.recovery import HandLook
    from twin.robot.world_model import WorldModel
    from twin.scenes.render import SceneRenderer

    rng = np.random.default_rng([seed, 0x10CA1])
    look_rng = np.random.default_rng([seed, 0x100C])
    if belief != "localized":
        draw = ErrorModel.zero().draw(rng, np.eye(3))
        return WorldModel.oracle(runner.scene), HandLook(runner.scene, draw, look_rng)
    renderer = SceneRenderer(runner.scene)
    capture = HoverCapture.take(runner.scene, renderer)
    draw = ErrorModel().draw(rng, capture.T_world_cam[:3, :3])
    world, _ = localized_world(runner.scene, capture, draw, rng, config.SYSTEM_ERROR_COMPENSATION)
    runner.arm_error = np.asarray(draw.arm_board, dtype=float)
    gripper = None
    if hand_eye_check:
        gripper = GripperModel(runner.scene)
        check, optical = hover_hand_eye(runner.scene, renderer, draw, look_rng, gripper)
        world = recalibrated(world, optical, capture.believed_camera(draw)[:3, :3])
        offset = ", ".join(f"{v:.1f}" for v in check.to_dict()["offset_mm"])
        print(f"play: hand-eye check: {'found' if check.found else 'not found'}, "
              f"calibration off by ({offset}) mm", flush=True)
    return world, HandLook(runner.scene, draw, look_rng, renderer, capture.hand_yaw,
                           capture.camera_from_tcp, gripper)


def _human(settings: GameSettings, engine_path: Path, stack):
    from twin.game.engine import Engine
    from twin.game.human import EngineMoves, ReplayMoves, SimulatedHuman

    source = None
    if settings.human_elo is not None or settings.replay is None:
        opponent = stack.enter_context(Engine(engine_path, elo=settings.human_elo))
        source = EngineMoves(opponent, depth=settings.human_depth)
    if settings.replay is not None:
        source = ReplayMoves(replayed_game(settings), fallback=source)
    return SimulatedHuman(source)


def replayed_game(settings: GameSettings):
    """The game ``--replay``/``--game`` name (None without a replay).

    Raises:
        twin.core.pgn.PgnError: A file that is not a PGN file, a game number it does not hold.
    """
    if settings.replay is None:
        return None
    from twin.core.pgn import read_games

    number = settings.game or 1
    return read_games(settings.replay, [number])[number]


def _explainer(settings: GameSettings):
    """The offline explainer, or the HTTP client when an endpoint and key are given."""
    from twin.game.explain import make_explainer

    model = {"model": settings.llm_model} if settings.llm_model else {}
    return make_explainer(settings.llm_endpoint, settings.llm_key, **model)


def play(settings: GameSettings, out: str | Path, resume: bool = False, human=None) -> dict:
    """Play (or resume) a game into ``out``; return its summary (see the module docstring).

    Args:
        human: A simulated human to use instead of the one the settings describe (tests).

    Raises:
        GameError: Bad settings, a folder holding another game, a missing engine...
    """
    import contextlib

    from twin.game.engine import Engine, find_engine
    from twin.game.perceive import oracle_reader
    from twin.game.turn import Table, human_turn, robot_turn
    from twin.robot.registry import PieceRegistry
    from twin.robot.runner import MotionRunner
    from twin.scenes.builder import SceneConfig, build_scene

    settings.check()
    engine_path = find_engine(settings.engine)
    replayed_game(settings)  # a bad PGN is found before anything is written
    record = GameRecord(out, settings.record_dict(), resume=resume)
    board = _board(settings, record.records)
    names = {c: ("chess-twin robot" if settings.side(c) == "robot" else "simulated human")
             for c in chess.COLORS}
    halted = None
    with contextlib.ExitStack() as stack:
        engine = stack.enter_context(Engine(engine_path))
        if human is None and "human" in (settings.white, settings.black):
            human = _human(settings, engine_path, stack)
        scene = build_scene(SceneConfig(fen=board.fen(), panda_path=settings.panda))
        runner = MotionRunner(scene, speed=settings.speed)
        world, hand = _belief(runner, settings.seed, settings.belief, settings.hand_eye_check)
        stack.callback(hand.close)
        if settings.video:
            from twin.robot.video import VideoRecorder

            recorder = VideoRecorder(runner.scene, settings.video)
            runner.executor.set_frame_callback(recorder.capture, recorder.fps)
            stack.callback(recorder.close)
        read = oracle_reader(runner.scene)
        if settings.perception == "models":
            from twin.game.sight import CAPTURE_SIZE, ModelsReader
            from twin.perception.shipped import resolve_models

            read = ModelsReader(runner.scene, resolve_models(settings.models), world.board_pose,
                                settings.capture_size or CAPTURE_SIZE,
                                np.random.default_rng([settings.seed, 0x5EE]),
                                runner=runner, panda=settings.panda)
            stack.callback(read.close)
        speaker = None
        if settings.speak:
            from twin.game.speech import Speaker

            speaker = Speaker(Path(out) / SPEECH)
            if speaker.note:
                print(f"play: {speaker.note}", flush=True)
        table = Table(runner, PieceRegistry.from_scene(runner.scene), world, engine, read,
                      human, _explainer(settings), settings.depth, settings.gestures,
                      truth=oracle_reader(runner.scene), speaker=speaker, hand=hand)
        while not board.is_game_over(claim_draw=True):
            if settings.plies is not None and len(record.records) >= settings.plies:
                break
            ply = len(record.records) + 1
            if settings.side(board.turn) == "human":
                rng = np.random.default_rng([settings.seed, ply])
                entry, halted = human_turn(table, board, ply, rng)
            else:
                entry, halted = robot_turn(table, board, ply)
                if entry.get("explanation"):
                    record.explanation(ply, entry["move"]["san"], entry["explanation"])
            record.append(entry)
            record.write_pgn(board, names[chess.WHITE], names[chess.BLACK])
            if halted:
                break
    result = board.result(claim_draw=True) if board.is_game_over(claim_draw=True) else "*"
    record.write_pgn(board, names[chess.WHITE], names[chess.BLACK], result)
    summary = summarize(record.records, record.settings, result, halted)
    record.write_summary(summary)
    timing_chart(record.records, Path(out) / TIMING)
    return summary
