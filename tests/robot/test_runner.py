"""Tests of twin.robot.runner: transits, going home and the runner's parts."""

from __future__ import annotations

import numpy as np
import pytest

from twin import config
from twin.robot.errors import GraspFailedError
from twin.robot.grasp_check import GraspOutcome
from twin.robot.runner import MotionRunner
from twin.robot.trajectory import JointLimits


@pytest.fixture
def runner(make_runner):
    return make_runner()


def test_a_runner_starts_at_rest_in_its_start_pose(runner, start_scene) -> None:
    assert runner.time == 0.0 and runner.speed == 1.0
    assert runner.scene is not start_scene  # a prepared copy
    assert np.array_equal(runner.home, runner.executor.arm_q())
    assert np.allclose(runner.limits.velocity, JointLimits.panda(1.0).velocity)
    assert runner.open_gap == config.GRIPPER_OPEN_WIDTH


def test_the_speed_scale_is_the_runners(start_scene, planner) -> None:
    slow = MotionRunner(start_scene, speed=config.SPEED_SCALE, planner=planner)
    assert np.allclose(slow.limits.velocity, JointLimits.panda(config.SPEED_SCALE).velocity)
    with pytest.raises(ValueError):
        MotionRunner(start_scene, speed=0.0, planner=planner)


def test_a_transit_and_the_way_home(runner) -> None:
    goal = runner.home + np.array([0.2, 0.0, 0.0, 0.15, 0.0, 0.0, 0.0])
    collisions: list = []
    runner.transit(goal, collisions=collisions)
    assert np.abs(runner.executor.arm_q() - goal).max() < 0.01  # settled on it
    assert collisions == []  # the checker found nothing in the air above the board
    runner.executor.move_gripper(0.0)
    runner.go_home()
    assert np.abs(runner.executor.arm_q() - runner.home).max() < 0.01
    assert runner.executor.finger_opening() == pytest.approx(config.GRIPPER_OPEN_WIDTH / 2,
                                                             abs=1e-3)


def test_a_failed_grasp_names_the_piece_and_the_reason() -> None:
    outcome = GraspOutcome("Pe2", False, 0.0, 0.001, 0.005, False, False, "nothing between them")
    error = GraspFailedError(outcome)
    assert str(error) == "grasp of Pe2 failed: nothing between them"
    assert error.outcome is outcome
