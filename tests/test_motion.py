"""Tests of the robot's motion in physics: one move of every kind, failures, gestures.

Each move is carried out at the Panda's full limits (speed 1.0, fewer simulated seconds) from a
freshly built scene, and verified from the simulator's truth by :func:`execute_move` itself.
"""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin import config
from twin.errors import IllegalMoveError
from twin.kinematics.errors import UnreachablePoseError
from twin.robot.executor import PhysicsBlowUpError
from twin.robot.gestures import GESTURES, UnknownGestureError, perform
from twin.robot.move import execute_move, summary
from twin.robot.runner import MotionRunner
from twin.scenes.builder import SceneConfig, build_scene

pytestmark = pytest.mark.slow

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


def runner_for(fen: str, **kwargs) -> MotionRunner:
    return MotionRunner(build_scene(SceneConfig(fen=fen, **kwargs)), speed=1.0)


@pytest.mark.parametrize("kind", list(MOVES))
def test_every_kind_of_move_succeeds_in_physics(kind: str) -> None:
    fen, uci, executed = MOVES[kind]
    runner = runner_for(fen)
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


def test_real_speed_scale_is_slower() -> None:
    fen, uci, _ = MOVES["slide"]
    fast = execute_move(runner_for(fen), chess.Board(fen), uci)
    slow_runner = MotionRunner(build_scene(SceneConfig(fen=fen)), speed=config.SPEED_SCALE)
    slow = execute_move(slow_runner, chess.Board(fen), uci)
    assert fast.success and slow.success
    assert slow.duration > fast.duration * 1.2
    assert slow.duration < 7.33  # the real robot's mean move at its speed scale


def test_a_piece_removed_before_the_grasp_is_a_failed_grasp() -> None:
    runner = runner_for(chess.STARTING_FEN)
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
    # The robot let go and went back to its start pose.
    assert np.abs(runner.executor.arm_q() - runner.home).max() < 0.01


def test_a_grasp_too_high_misses_the_piece(monkeypatch: pytest.MonkeyPatch) -> None:
    from twin.core import grasp_geometry

    real = grasp_geometry.grasp_height
    monkeypatch.setattr(grasp_geometry, "grasp_height", lambda pt: real(pt) + 0.06)
    runner = runner_for(chess.STARTING_FEN)
    report = execute_move(runner, chess.Board(), "e2e4")
    assert not report.success and not report.grasps_ok
    assert report.steps[0].grasp is not None and not report.steps[0].grasp.success


def test_an_unreachable_target_is_reported_before_moving() -> None:
    far = config.BoardPose(y=1.40)  # the board beyond the arm's reach
    runner = runner_for(chess.STARTING_FEN, board_pose=far)
    q0 = runner.executor.arm_q()
    with pytest.raises(UnreachablePoseError):
        execute_move(runner, chess.Board(), "e2e4")
    assert runner.time == 0.0
    assert np.array_equal(runner.executor.arm_q(), q0)


def test_an_illegal_move_is_refused() -> None:
    runner = runner_for(chess.STARTING_FEN)
    with pytest.raises(IllegalMoveError, match="e2e5"):
        execute_move(runner, chess.Board(), "e2e5")


def test_a_blow_up_is_detected() -> None:
    runner = runner_for(chess.STARTING_FEN)
    body = runner.scene.model.body("piece_pa7")
    dof = runner.scene.model.jnt_dofadr[body.jntadr[0]]
    runner.scene.data.qvel[dof + 2] = 50.0  # the pawn shoots up
    with pytest.raises(PhysicsBlowUpError, match="pa7"):
        runner.executor.hold(0.05)
    runner.scene.data.qpos[0] = np.nan
    with pytest.raises(PhysicsBlowUpError, match="non-finite"):
        runner.executor.check_health()


@pytest.mark.parametrize("name", list(GESTURES))
def test_gestures_run(name: str) -> None:
    runner = runner_for(chess.STARTING_FEN)
    report = perform(runner, name)
    assert report.success, report
    assert report.duration > 0.3
    assert np.abs(runner.executor.arm_q() - runner.home).max() < 0.01


def test_unknown_gesture() -> None:
    with pytest.raises(UnknownGestureError, match="wave"):
        perform(runner_for(chess.STARTING_FEN), "wave")


def test_a_piece_lost_on_the_way_is_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    """The knight is teleported out of the fingers during the hop: reported, not placed."""
    runner = runner_for(chess.STARTING_FEN)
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
