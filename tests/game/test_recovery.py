"""Tests of twin.game.recovery: what the robot does after a failed grasp, from what it sees.

The decisions are tested with a scripted reader, hand camera and arm (no physics); one test
lets a pawn slip in physics and drop onto its target square.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import chess
import mujoco
import numpy as np
import pytest

from twin import config
from twin.game.recovery import MAX_REGRASPS, failed_step, recover
from twin.robot.grasp_check import GraspOutcome
from twin.robot.move import MoveReport, StepReport
from twin.robot.registry import PieceRegistry
from twin.robot.world_model import WorldModel

E2E4 = chess.Move.from_uci("e2e4")


def _failed(uci: str, steps: list[tuple[str, str, bool]]) -> MoveReport:
    """A report whose last step's grasp failed (the earlier ones held)."""
    report = MoveReport(chess.STARTING_FEN, uci, uci + "00000", "slide",
                        error="grasp failed: the fingers closed on nothing")
    for text, piece, ok in steps:
        report.steps.append(StepReport(text, "slide", piece, grasp=GraspOutcome(
            piece, ok, 0.0, 0.0, 0.0, ok, ok, "" if ok else "nothing between them")))
    return report


class Reader:
    """The robot's reading of the board: the given placement every time."""

    def __init__(self, placement: str):
        self.placement = chess.BaseBoard(placement)
        self.readings = 0

    def __call__(self, attempt, previous=None, moved=False):
        self.readings += 1
        return self.placement


class Hand:
    """The hand camera's look: found at ``xy`` or not found."""

    def __init__(self, found: bool, xy=(0.4, 0.01)):
        self.found, self.xy, self.looked = found, xy, []

    def look(self, runner, world, step, name):
        self.looked.append(name)
        return SimpleNamespace(found=self.found, xy=self.xy,
                               to_dict=lambda: {"found": self.found, "xy_mm": list(self.xy)})


def _table(reader, hand, start_scene):
    runner = SimpleNamespace(scene=None, homed=0)
    runner.go_home = lambda: setattr(runner, "homed", runner.homed + 1)
    return SimpleNamespace(runner=runner, registry=PieceRegistry.from_scene(start_scene),
                           world=WorldModel(config.BoardPose()), read=reader, hand=hand)


def test_the_failed_step_is_the_one_whose_grasp_failed():
    assert failed_step(_failed("e2e4", [("slide P e2->e4", "Pe2", False)])) == 0
    assert failed_step(_failed("d1d7", [("remove p d7->box", "pd7", True),
                                        ("slide Q d1->d7", "Qd1", False)])) == 1
    assert failed_step(MoveReport(chess.STARTING_FEN, "e2e4", "e2e400000", "slide")) is None


def test_an_untouched_board_is_tried_again_where_the_hand_camera_found_the_piece(
        start_scene, monkeypatch):
    tried = []

    def execute_move(runner, board, move, registry=None, world=None, before=None):
        tried.append(world)
        return MoveReport(board.fen(), move.uci(), "e2e400000", "slide", success=True)

    monkeypatch.setattr("twin.robot.move.execute_move", execute_move)
    reader, hand = Reader(chess.STARTING_BOARD_FEN), Hand(True)
    table = _table(reader, hand, start_scene)
    report, attempts = recover(table, chess.Board(), E2E4,
                               _failed("e2e4", [("slide P e2->e4", "Pe2", False)]), {})
    assert report.success and len(tried) == 1 and hand.looked == ["Pe2"]
    assert tried[0].piece_at("Pe2", chess.E2) == pytest.approx(hand.xy)
    assert table.world.piece_xy == {}  # the correction is for that try only
    assert [a["decision"] for a in attempts] == ["try again"]
    assert attempts[0]["board_look"]["outcome"] == "NoChange"
    assert attempts[0]["steps"][0]["grasp"]["success"] is False


def test_it_gives_up_after_the_last_try(start_scene, monkeypatch):
    monkeypatch.setattr("twin.robot.move.execute_move",
                        lambda *a, **k: _failed("e2e4", [("slide P e2->e4", "Pe2", False)]))
    table = _table(Reader(chess.STARTING_BOARD_FEN), Hand(True), start_scene)
    report, attempts = recover(table, chess.Board(), E2E4,
                               _failed("e2e4", [("slide P e2->e4", "Pe2", False)]), {})
    assert not report.success and len(attempts) == MAX_REGRASPS
    assert all(a["decision"] == "try again" for a in attempts)


def test_a_piece_the_hand_camera_does_not_find_halts(start_scene):
    table = _table(Reader(chess.STARTING_BOARD_FEN), Hand(False), start_scene)
    report, attempts = recover(table, chess.Board(), E2E4,
                               _failed("e2e4", [("slide P e2->e4", "Pe2", False)]), {})
    assert attempts[0]["decision"].startswith("halt: the hand camera does not find")
    assert "did not find the piece standing" in report.error and table.runner.homed == 1


@pytest.mark.parametrize("placement, steps, uci", [
    # The pawn fell over on e2: the board shows neither position.
    ("rnbqkbnr/pppppppp/8/8/8/8/PPPP1PPP/RNBQKBNR", [("slide P e2->e4", "Pe2", False)], "e2e4"),
    # A capture half done (the captured pawn in the box, the queen's grasp failed): the board
    # is not the position before the move, and trying the whole move again cannot be right.
    ("rnbqkbnr/ppp1pppp/8/8/8/8/PPP1PPPP/RNBQKBNR", [("remove p d7->box", "pd7", True),
                                                    ("slide Q d1->d7", "Qd1", False)], "d1d7"),
])
def test_a_board_that_is_not_the_position_before_the_move_halts(start_scene, placement, steps,
                                                                uci):
    board = chess.Board("rnbqkbnr/pppppppp/8/8/8/8/PPP1PPPP/RNBQKBNR w KQkq - 0 1") \
        if uci == "d1d7" else chess.Board()
    hand = Hand(True)
    table = _table(Reader(placement), hand, start_scene)
    report, attempts = recover(table, board, chess.Move.from_uci(uci), _failed(uci, steps), {})
    assert attempts[0]["decision"].startswith("halt: the board does not show")
    assert "then the board read" in report.error and hand.looked == []


def test_a_slipped_pawn_that_dropped_onto_its_square_completes_the_move(start_scene):
    """In physics: a pawn 13 mm off its centre slips in the fingers on its way to e4 and drops
    there; the robot sees e4 played, books it and verifies it (off centre: recorded)."""
    from twin.game.perceive import oracle_reader
    from twin.robot.move import execute_move
    from twin.robot.runner import MotionRunner
    from twin.robot.verify import piece_positions
    from twin.board_geometry import board_to_world, square_centre_board
    from twin.scenes.builder import set_piece_pose

    runner = MotionRunner(start_scene, speed=config.SPEED_SCALE)
    scene = runner.scene
    registry = PieceRegistry.from_scene(scene)
    _, rot = scene.piece_pose("Pe2")
    set_piece_pose(scene.data, "Pe2", board_to_world(square_centre_board(chess.E2)
                                                     + np.array([0.006, 0.012]),
                                                     scene.config.board_pose),
                   math.atan2(rot[1, 0], rot[0, 0]))
    mujoco.mj_forward(scene.model, scene.data)
    runner.executor.hold(0.2)
    world = WorldModel.oracle(scene)
    table = SimpleNamespace(runner=runner, registry=registry, world=world,
                            read=oracle_reader(scene), hand=None)
    before = piece_positions(scene)
    first = execute_move(runner, chess.Board(), E2E4, registry=registry, world=world)
    assert not first.success and "slipped" in first.error
    report, attempts = recover(table, chess.Board(), E2E4, first, before)
    assert [a["decision"] for a in attempts] == ["the board shows the move done: it stands"]
    assert registry.on_board[chess.E4] == "Pe2" and chess.E2 not in registry.on_board
    assert report.verification is not None and report.verification.position_holds
    assert "Pe2" in report.verification.off_centre_mm

