"""Tests of twin.robot.executor: physics steps, driving the arm and the gripper, health checks."""

from __future__ import annotations

import numpy as np
import pytest

from twin import config
from twin.core import motion_config
from twin.robot.errors import PhysicsBlowUpError
from twin.robot.trajectory import Trajectory, joint_move


@pytest.fixture
def runner(make_runner):
    return make_runner()


def test_a_blow_up_is_detected(runner) -> None:
    body = runner.scene.model.body("piece_pa7")
    dof = runner.scene.model.jnt_dofadr[body.jntadr[0]]
    runner.scene.data.qvel[dof + 2] = 50.0  # the pawn shoots up
    with pytest.raises(PhysicsBlowUpError, match="pa7"):
        runner.executor.hold(0.05)
    runner.scene.data.qpos[0] = np.nan
    with pytest.raises(PhysicsBlowUpError, match="non-finite"):
        runner.executor.check_health()


def test_holding_keeps_the_arm_still_and_films_at_the_frame_rate(runner) -> None:
    ex = runner.executor
    frames: list[float] = []
    ex.set_frame_callback(lambda e: frames.append(e.time), fps=50.0)
    q0 = ex.arm_q()
    ex.hold(0.2)
    assert ex.time == pytest.approx(0.2)
    assert np.abs(ex.arm_q() - q0).max() < 1e-3  # gravity compensated: no sag
    # The first frame at the first step, then one every 1/50 s: t = 0, 0.02, ..., 0.2.
    assert frames[0] == pytest.approx(ex.dt) and len(frames) == 11
    assert np.allclose(np.diff(frames[1:]), 0.02)
    ex.set_frame_callback(None)
    ex.hold(0.02)
    assert len(frames) == 11


def test_the_arm_tracks_a_joint_move(runner) -> None:
    ex = runner.executor
    goal = ex.arm_q() + np.array([0.15, -0.1, 0.0, 0.1, 0.0, 0.1, 0.2])
    traj = joint_move(ex.arm_q(), goal, runner.limits, ex.dt)
    ex.run(traj)
    assert ex.time == pytest.approx(traj.duration, abs=ex.dt)
    assert np.abs(ex.arm_q() - goal).max() < 0.01  # the feed-forward keeps it close at the end
    held = ex.settle(goal)
    assert held < 0.5 and np.abs(ex.arm_q() - goal).max() < 0.01


def test_a_trajectory_at_another_rate_is_refused(runner) -> None:
    wrong = Trajectory.hold(runner.executor.arm_q(), 0.01, runner.executor.dt * 2)
    with pytest.raises(ValueError, match="physics steps"):
        runner.executor.run(wrong)


def test_the_gripper_closes_on_nothing_and_opens_again(runner) -> None:
    ex = runner.executor
    assert ex.finger_opening() == pytest.approx(config.GRIPPER_OPEN_WIDTH / 2, abs=1e-3)
    closed = ex.move_gripper(0.0)
    assert closed.settled and closed.opening < 0.001 and closed.duration > 0.0
    opened = ex.move_gripper(config.GRIPPER_OPEN_WIDTH)
    assert opened.settled
    assert opened.opening == pytest.approx(config.GRIPPER_OPEN_WIDTH / 2, abs=1e-3)


def test_settling_waits_for_the_arm_to_be_at_rest_not_only_there(runner) -> None:
    ex = runner.executor
    goal = ex.arm_q()
    assert ex.settle(goal) == 0.0  # at rest on it: no fixed wait
    ex.data.qvel[ex.arm_dof[0]] = 0.05  # on the goal but moving
    held = ex.settle(goal)
    assert 0.0 < held < motion_config.SETTLE_TIMEOUT
    assert abs(ex.data.qvel[ex.arm_dof]).max() < motion_config.SETTLE_SPEED


def test_a_release_goes_on_once_the_fingers_are_clear(runner) -> None:
    ex = runner.executor
    closed = ex.move_gripper(0.0)
    clear = closed.opening + motion_config.RELEASE_CLEARANCE
    released = ex.move_gripper(config.GRIPPER_OPEN_WIDTH, until=clear)
    assert released.settled and clear <= released.opening < clear + 0.001
    full = ex.move_gripper(config.GRIPPER_OPEN_WIDTH)  # the fingers went on opening
    assert full.opening == pytest.approx(config.GRIPPER_OPEN_WIDTH / 2, abs=1e-3)
    assert released.duration < closed.duration
