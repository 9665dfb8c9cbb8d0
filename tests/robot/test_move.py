"""Tests of twin.robot.move: one move of every kind in physics, its failures and its report.

Each move is carried out at the Panda's full limits (speed 1.0, fewer simulated seconds) from a
fresh copy of its position's scene, and verified from the simulator's truth by
:func:`execute_move` itself.
"""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin import config
from twin.core import movecode
from twin.errors import IllegalMoveError, MoveCodeError
from twin.kinematics.errors import UnreachablePoseError
from twin.robot.errors import UnreachablePositionError
from twin.robot.grasp_check import GraspOutcome
from twin.robot.move import MoveReport, StepReport, execute_move, move_kind, parse_move, summary

CASTLING_FEN = "r3k2r/pppq1ppp/2npbn2/2b1p3/2B1P3/2NPBN2/PPPQ1PPP/R3K2R w KQkq - 0 8"
MOVES = {
    "slide": (chess.STARTING_FEN, "e2e4", ["slide"]),
    "hop": (chess.STARTING_FEN, "g1f3", ["hop"]),
    "capture": ("rnbqkbnr/ppp1pppp/8/3p4/4P3/8/PPPP1PPP/RNBQKBNR w KQkq d6 0 2", "e4d5",
                ["remove", "slide"]),
    "castling_kingside": (CASTLING_FEN, "e1g1", ["slide", "hop"]),
    "castling_queenside": (CASTLING_FEN, "e1c1", ["slide", "hop"]),
    "en_passant": ("rnbqkbnr/ppp1p1pp/8/3pPp2/8/8/PPPP1PPP/RNBQKBNR w KQkq f6 0 3", "e5f6",
                   ["remove", "slide"]),
    "promotion": ("8/1P3k2/8/8/8/8/5K2/8 w - - 0 1", "b7b8q", ["remove", "place_reserve"]),
}


@pytest.mark.slow
@pytest.mark.parametrize("kind", list(MOVES))
def test_every_kind_of_move_succeeds_in_physics(kind: str, make_runner) -> None:
    fen, uci, executed = MOVES[kind]
    runner = make_runner(fen)
    report = execute_move(runner, chess.Board(fen), uci)
    assert report.success, summary(report)
    assert [s.executed_as for s in report.steps] == executed
    assert report.grasps_ok
    assert report.verification is not None and report.verification.success
    assert report.verification.max_displacement_mm < config.SQUARE_SIZE * 1000  # sanity
    assert max(report.verification.placement_errors_mm.values()) < 10.0
    assert 1.0 < report.duration < 30.0
    # Back at the start pose, gripper open.
    assert np.abs(runner.executor.arm_q() - runner.home).max() < 0.01
    assert runner.executor.finger_opening() == pytest.approx(config.GRIPPER_OPEN_WIDTH / 2, abs=1e-3)
    data = report.to_dict()
    assert data["success"] and data["code"].startswith(uci)
    after = chess.Board(fen)
    after.push_uci(uci)
    assert data["fen"] == chess.Board(fen).fen() and data["fen_after"] == after.fen()


@pytest.mark.slow
def test_real_speed_scale_is_slower(make_runner) -> None:
    fen, uci, _ = MOVES["slide"]
    fast = execute_move(make_runner(fen), chess.Board(fen), uci)
    slow = execute_move(make_runner(fen, speed=config.SPEED_SCALE), chess.Board(fen), uci)
    assert fast.success and slow.success
    assert slow.duration > fast.duration * 1.2
    assert slow.duration < 7.33  # the real robot's mean move at its speed scale


@pytest.mark.slow
def test_a_piece_removed_before_the_grasp_is_a_failed_grasp(make_runner) -> None:
    runner = make_runner()
    # Take the pawn away from e2 (into the capture box) after the scene was built.
    body = runner.scene.model.body("piece_Pe2")
    adr = runner.scene.model.jnt_qposadr[body.jntadr[0]]
    runner.scene.data.qpos[adr:adr + 3] = [config.CAPTURE_BOX_CENTRE[0],
                                           config.CAPTURE_BOX_CENTRE[1], 0.01]
    report = execute_move(runner, chess.Board(), "e2e4")
    assert not report.success
    assert not report.grasps_ok
    grasp = report.steps[0].grasp
    assert grasp is not None and not grasp.success
    assert "nothing between them" in grasp.reason
    assert "grasp of Pe2 failed" in report.error
    assert report.fen_after is None and report.to_dict()["fen_after"] is None
    # The robot let go and went back to its start pose.
    assert np.abs(runner.executor.arm_q() - runner.home).max() < 0.01


@pytest.mark.slow
def test_a_grasp_too_high_misses_the_piece(monkeypatch: pytest.MonkeyPatch, make_runner) -> None:
    from twin.core import grasp_geometry

    real = grasp_geometry.grasp_height
    monkeypatch.setattr(grasp_geometry, "grasp_height", lambda pt: real(pt) + 0.06)
    runner = make_runner()
    report = execute_move(runner, chess.Board(), "e2e4")
    assert not report.success and not report.grasps_ok
    assert report.steps[0].grasp is not None and not report.steps[0].grasp.success


@pytest.mark.slow
def test_an_unreachable_target_is_reported_before_moving(make_runner) -> None:
    far = config.BoardPose(y=1.40)  # the board beyond the arm's reach
    runner = make_runner(chess.STARTING_FEN, board_pose=far)
    q0 = runner.executor.arm_q()
    with pytest.raises(UnreachablePoseError):
        execute_move(runner, chess.Board(), "e2e4")
    assert runner.time == 0.0
    assert np.array_equal(runner.executor.arm_q(), q0)


def test_an_illegal_move_is_refused(make_runner) -> None:
    runner = make_runner()
    with pytest.raises(IllegalMoveError, match="e2e5"):
        execute_move(runner, chess.Board(), "e2e5")


@pytest.mark.parametrize("fen, flag", [
    ("4k3/8/8/8/8/8/8/K3K3 w - - 0 1", "TOO_MANY_KINGS"),
    ("4k3/8/8/8/8/8/4r3/4K3 b - - 0 1", "OPPOSITE_CHECK"),
])
def test_a_position_no_game_reaches_is_refused_before_moving(fen: str, flag: str,
                                                              make_runner) -> None:
    runner = make_runner()  # the start scene: the check looks at the board it is given
    q0 = runner.executor.arm_q()
    board = chess.Board(fen)
    legal = next(iter(board.legal_moves))  # python-chess still lists moves in such positions
    with pytest.raises(UnreachablePositionError, match=flag):
        execute_move(runner, board, legal)
    assert runner.time == 0.0 and np.array_equal(runner.executor.arm_q(), q0)


@pytest.mark.slow
def test_a_piece_lost_on_the_way_is_reported(monkeypatch: pytest.MonkeyPatch, make_runner) -> None:
    """The knight is teleported out of the fingers during the hop: reported, not placed."""
    runner = make_runner()
    real_run = runner.executor.run
    calls = {"n": 0}

    def run(traj):
        calls["n"] += 1
        if calls["n"] == 4:  # the carry line: the piece is in the hand now
            body = runner.scene.model.body("piece_Ng1")
            adr = runner.scene.model.jnt_qposadr[body.jntadr[0]]
            runner.scene.data.qpos[adr:adr + 3] = [config.CAPTURE_BOX_CENTRE[0],
                                                   config.CAPTURE_BOX_CENTRE[1], 0.01]
        real_run(traj)

    monkeypatch.setattr(runner.executor, "run", run)
    report = execute_move(runner, chess.Board(), "g1f3")
    assert not report.success
    assert "slipped" in report.error
    assert report.steps[0].grasp is not None and not report.steps[0].grasp.success


@pytest.mark.parametrize("kind", list(MOVES))
def test_move_kinds(kind: str) -> None:
    fen, uci, _ = MOVES[kind]
    board = chess.Board(fen)
    move = chess.Move.from_uci(uci)
    expected = "castling" if kind.startswith("castling") else kind
    assert move_kind(board, move, movecode.encode(board, move)) == expected


def test_moves_are_given_as_uci_or_python_chess() -> None:
    board = chess.Board()
    move = chess.Move.from_uci("g1f3")
    assert parse_move(board, move) is move and parse_move(board, "g1f3") == move
    with pytest.raises(MoveCodeError):
        parse_move(board, "knight to f3")


def test_the_report_as_json_and_its_summary() -> None:
    grasp = GraspOutcome("Ng1", True, 0.00349, 0.0015, 0.0057, True, True)
    step = StepReport("hop N g1->f3", "hop", "Ng1", 4.8801, grasp)
    report = MoveReport(chess.STARTING_FEN, "g1f3", "g1f310000", "hop", success=True,
                        duration=6.4123, speed=0.6, steps=[step], planning_wall=1.2,
                        simulation_wall=3.2, fen_after="after")
    data = report.to_dict()
    assert data["fen_after"] == "after" and data["duration_s"] == 6.412
    assert data["steps"][0]["grasp"]["finger_gap_mm"] == 6.98
    assert data["steps"][0]["duration_s"] == 4.88 and data["grasps_ok"]
    assert report.real_time_factor == pytest.approx(6.4123 / 3.2)
    text = summary(report)
    assert text.startswith("g1f310000 (hop) ok in 6.41 s sim at speed 0.6; grasps ok")
    failed = MoveReport(chess.STARTING_FEN, "e2e4", "e2e400000", "slide", error="it fell")
    assert summary(failed).endswith(": it fell") and "FAILED" in summary(failed)
    assert failed.to_dict()["fen_after"] is None


def test_a_step_no_strict_plan_reaches_is_planned_with_relaxed_lines(monkeypatch) -> None:
    from twin.kinematics.errors import UnreachablePoseError
    from twin.robot.move import plan_chains
    from twin.robot.registry import PieceRegistry
    from twin.robot.runner import MotionRunner
    from twin.robot.world_model import WorldModel
    from twin.scenes.builder import build_scene

    runner = MotionRunner(build_scene())
    plan = runner.planner.plan
    seen = []

    def strict_fails(chain, q, penalty=None, **kw):
        seen.append(runner.planner.relaxed_lines)
        if not runner.planner.relaxed_lines:
            raise UnreachablePoseError("the hand cannot point down: not converging")
        return plan(chain, q, penalty, **kw)

    monkeypatch.setattr(runner.planner, "plan", strict_fails)
    board = chess.Board()
    planned = plan_chains(runner, board, chess.Move.from_uci("e2e4"),
                          PieceRegistry.from_scene(runner.scene), WorldModel.oracle(runner.scene))
    assert [kind for _, kind in planned] == ["slide"]
    assert seen == [False, False, True] and runner.planner.relaxed_lines is False
