"""Tests of twin.game.loop: short games in physics with oracle perception, from crafted positions.

Each game is a ply or two at search depth 1-3 with the oracle belief (no localization render), so
that a robot move costs its few seconds of physics and nothing more.
"""

import json

import chess
import pytest

from twin.game.errors import GameError
from twin.game.human import Imprecision, SimulatedHuman, apply_move
from twin.game.loop import GameSettings, play


@pytest.fixture(scope="module", autouse=True)
def _stockfish(stockfish_path):
    """Every test here plays with Stockfish (tests/game/conftest.py)."""


class Scripted:
    """A human who plays the given moves in turn."""

    def __init__(self, *moves):
        self.moves = [chess.Move.from_uci(m) for m in moves]

    def next_move(self, board):
        return self.moves.pop(0)


class TwoMoves:
    """A human who leaves the board two moves on: his own and another of the robot's pieces."""

    def play(self, scene, executor, registry, board, rng):
        done = apply_move(scene, executor, registry, board, chess.Move.from_uci("e2e4"), rng)
        after = board.copy()
        after.push_uci("e2e4")
        apply_move(scene, executor, registry, after, chess.Move.from_uci("e7e5"), rng)
        return done


def _settings(fen, plies, **kw):
    return GameSettings(fen=fen, plies=plies, depth=kw.pop("depth", 2), belief="truth",
                        gestures=kw.pop("gestures", False),
                        perception=kw.pop("perception", "oracle"), **kw)


def _log(out):
    return [json.loads(line) for line in (out / "log.jsonl").read_text().splitlines()]


@pytest.mark.slow
def test_the_robot_captures_and_the_human_castles(tmp_path):
    # The robot (White) takes the hanging queen; the human (Black) then castles short.
    fen = "4k2r/8/8/3q4/4P3/8/8/4K3 w k - 0 1"
    human = SimulatedHuman(Scripted("e8g8"))
    summary = play(_settings(fen, 2, seed=4), tmp_path, human=human)
    log = _log(tmp_path)
    assert [r["move"]["san"] for r in log] == ["exd5", "O-O"]
    robot, reply = log
    assert robot["move"]["kind"] == "capture" and robot["verified"] and all(robot["move"]["grasps"])
    assert reply["move"]["kind"] == "castling"
    assert reply["perception"]["outcome"] == "MoveFound" and reply["perception"]["uci"] == "e8g8"
    assert reply["recognized_placement"] == reply["true_placement"]
    assert summary["captures"] == 1 and summary["undetected_perception_errors"] == 0
    assert summary["halted"] is None and summary["plies"] == 2
    pgn = (tmp_path / "game.pgn").read_text()
    assert "exd5 O-O" in pgn and '[Seed "4"]' in pgn and f'[FEN "{fen}"]' in pgn
    assert "exd5" in (tmp_path / "explanations.txt").read_text()
    assert (tmp_path / "timing.png").stat().st_size > 1000
    timing = robot["timing"]
    assert timing["execution_sim_s"] > 1.0 and timing["search_s"] >= 0.0


def test_the_robot_promotes_with_a_reserve_piece_and_says_so(tmp_path, monkeypatch):
    from twin.game import speech

    espeak = tmp_path / "espeak-ng"  # stands in for espeak-ng: "-w FILE TEXT" writes TEXT
    espeak.write_text('#!/bin/sh\nprintf "%s" "$3" > "$2"\n')
    espeak.chmod(0o755)
    which = speech.shutil.which
    monkeypatch.setattr(speech.shutil, "which",
                        lambda name, **kw: str(espeak) if name == "espeak-ng" else which(name, **kw))
    out = tmp_path / "game"
    summary = play(_settings("6k1/4P3/6K1/8/8/8/8/8 w - - 0 1", 1, speak=True), out)  # e8=Q#
    (record,) = _log(out)
    assert record["move"]["kind"] == "promotion" and record["move"]["uci"].startswith("e7e8")
    assert record["verified"] and summary["promotions"] == 1
    assert [s["executed_as"] for s in record["move"]["steps"]][-1] == "place_reserve"
    assert record["verification_look"]["outcome"] == "MoveFound"
    spoken = record["speech"]
    assert spoken["sentences"] and len(spoken["wav"]) == len(spoken["sentences"])
    texts = [(out / "speech" / name).read_text() for name in spoken["wav"]]
    assert texts == spoken["sentences"] and " ".join(texts) == record["explanation"].strip()


@pytest.mark.parametrize("fen, uci, kind", [
    ("4k3/8/8/3Pp3/8/8/8/4K3 w - e6 0 2", "d5e6", "en_passant"),  # Black's e7-e5 just played
    ("4k3/1P6/8/8/8/8/8/4K3 w - - 0 1", "b7b8n", "promotion"),  # an under-promotion
])
def test_a_human_en_passant_and_promotion_are_seen(tmp_path, fen, uci, kind):
    # The human is White here, so that the game is the human's ply alone.
    human = SimulatedHuman(Scripted(uci), Imprecision())
    play(_settings(fen, 1, white="human", black="robot"), tmp_path, human=human)
    (record,) = _log(tmp_path)
    assert record["perception"]["uci"] == uci and record["move"]["kind"] == kind
    assert record["evaluation"]["depth"] > 0
    assert not record["undetected_perception_error"]


def test_a_board_left_illegal_halts_with_what_the_operator_is_asked(tmp_path):
    summary = play(_settings("startpos", 4, white="human", black="robot"), tmp_path,
                   human=TwoMoves())
    (record,) = _log(tmp_path)
    assert record["perception"]["outcome"] == "Halt"
    assert "two moves" in record["halt"] and summary["halted"] == record["halt"]
    assert summary["plies"] == 1 and summary["undetected_perception_errors"] == 0
    assert "1." not in (tmp_path / "game.pgn").read_text().split("\n\n")[-1]  # no move recorded


def test_settings_no_game_can_be_played_with_are_refused(tmp_path):
    for settings, word in [(GameSettings(white="human", black="human"), "both human"),
                           (GameSettings(game=2), "--replay"),
                           (GameSettings(white="nobody"), "robot or human")]:
        with pytest.raises(GameError, match=word):
            play(settings, tmp_path / "x")
    assert not (tmp_path / "x").exists()


def test_a_folder_holding_a_game_needs_resume(tmp_path):
    (tmp_path / "game.json").write_text("{}")
    with pytest.raises(GameError, match="--resume"):
        play(_settings("startpos", 1), tmp_path)
    with pytest.raises(GameError, match="started with"):
        play(_settings("startpos", 1), tmp_path, resume=True)
    assert (tmp_path / "game.json").read_text() == "{}"


@pytest.mark.slow
def test_a_models_turn_reads_the_camera_and_halts_on_what_it_cannot_explain(tmp_path, monkeypatch):
    # Untrained classifiers read nonsense from a small capture of the ready view: the check
    # must catch it (a halt with the squares that differ), never let it through as a move.
    import torch

    from twin.perception.networks import build_network
    from twin.train.checkpoint import save_checkpoint

    torch.manual_seed(0)
    models = tmp_path / "models"
    for task, classes, hw in (("occupancy", 2, [32, 32]), ("piece", 12, [64, 32])):
        save_checkpoint(models / task, build_network("small_cnn", classes).eval(),
                        {"task": task, "arch": "small_cnn", "input_hw": hw})
    settings = _settings("startpos", 1, white="human", black="robot", perception="models",
                         models=str(models), capture_size=(320, 180))
    summary = play(settings, tmp_path / "game", human=SimulatedHuman(Scripted("e2e4")))
    (record,) = _log(tmp_path / "game")
    perception = record["perception"]
    assert perception["last_capture"]["view"] in ("ready", "side_left")
    assert record["recognized_placement"] != record["true_placement"]
    assert perception["outcome"] == "Halt" and summary["halted"] == record["halt"]
    assert summary["undetected_perception_errors"] == 0 and summary["perception"] == "models"

    from twin.perception import shipped
    from twin.perception.errors import CheckpointError

    monkeypatch.setattr(shipped, "SHIPPED_DIR", tmp_path / "no_weights")  # a stripped install
    with pytest.raises(CheckpointError, match="no shipped .* weights.*--models DIR"):
        play(_settings("startpos", 1, perception="models"), tmp_path / "other")


def test_a_human_blunder_gets_a_shake_of_the_hand(tmp_path):
    # 1. e4 e5 2. Qh5 Nc6, and the human (White) gives the queen away: 3. Qxf7+?? Kxf7.
    fen = "r1bqkbnr/pppp1ppp/2n5/4p2Q/4P3/8/PPPP1PPP/RNB1KBNR w KQkq - 2 3"
    human = SimulatedHuman(Scripted("h5f7"), Imprecision.exact())
    play(_settings(fen, 1, white="human", black="robot", gestures=True), tmp_path, human=human)
    (record,) = _log(tmp_path)
    assert record["evaluation"]["cp"] < record["evaluation_before"]["cp"] - 300
    assert record["gesture"] == "shake" and record["gesture_report"]["success"]
    assert record["timing"]["simulated_s"] > 1.0  # the settle's 0.2 s and the gesture's


def test_a_halted_game_cannot_be_resumed(tmp_path):
    play(_settings("startpos", 4, white="human", black="robot"), tmp_path, human=TwoMoves())
    with pytest.raises(GameError, match="halted at ply 1"):
        play(_settings("startpos", 4, white="human", black="robot"), tmp_path, resume=True)


def test_a_move_the_robot_cannot_plan_halts_the_game_with_the_reason(tmp_path, monkeypatch):
    from twin.kinematics.errors import UnreachablePoseError

    def unreachable(*args, **kwargs):
        raise UnreachablePoseError("the hand cannot point down at [0.1, 0.2, 0.05]")

    monkeypatch.setattr("twin.robot.move.execute_move", unreachable)
    summary = play(_settings(chess.STARTING_FEN, 2), tmp_path)
    assert summary["plies"] == 1 and "cannot be planned" in summary["halted"]
    last = _log(tmp_path)[-1]
    assert last["move"]["success"] is False and "cannot point down" in last["halt"]
    assert (tmp_path / "summary.json").is_file()


@pytest.mark.slow
def test_a_robot_that_checks_its_calibration_on_its_gripper_aims_at_the_true_squares():
    import numpy as np

    from twin import config
    from twin.board_geometry import square_centre_world
    from twin.game.loop import _belief
    from twin.perception.localization_scene import true_board_pose
    from twin.robot.runner import MotionRunner
    from twin.scenes.builder import SceneConfig, build_scene

    errors = {}
    for check in (False, True):
        runner = MotionRunner(build_scene(SceneConfig(fen=chess.STARTING_FEN)))
        world, hand = _belief(runner, 9, "localized", check)  # seed 9: a bad calibration draw
        try:
            aim = world.square_xy(chess.E2) + world.commanded_offset()[:2] + runner.arm_error[:2]
            truth = square_centre_world(chess.E2, true_board_pose(runner.scene))[:2]
            errors[check] = float(np.linalg.norm(aim - truth))
            assert (hand.gripper is not None) == check
            expected = (0.0, 0.0) if check else config.SYSTEM_ERROR_COMPENSATION
            assert world.compensation == pytest.approx(expected)
        finally:
            hand.close()
    assert errors[False] > 0.008  # 11-14 mm off even with the paper's compensation
    assert errors[True] < 0.0025
    with pytest.raises(GameError, match="--hand-eye-check needs --belief localized"):
        GameSettings(hand_eye_check=True, belief="truth").check()
