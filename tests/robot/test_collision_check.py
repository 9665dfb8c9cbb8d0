"""Tests of twin.robot.collision_check: penetrating contacts along arm paths, kinematically."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin import config
from twin.board_geometry import square_centre_world
from twin.core import grasp_geometry, motion_config
from twin.robot.collision_check import Collision


@pytest.fixture(scope="module")
def runner(make_runner):
    return make_runner()


def _hand_at(runner, square: str, z: float) -> np.ndarray:
    """Arm angles with the TCP over a square's centre at world height z, hand pointing down."""
    centre = square_centre_world(chess.parse_square(square), runner.scene.config.board_pose)
    return runner.planner.ik.solve(np.array([centre[0], centre[1], z]), motion_config.HAND_YAW)


def test_the_start_pose_touches_nothing(runner) -> None:
    open_q = config.GRIPPER_OPEN_WIDTH / 2
    assert runner.checker.check("home", np.array([runner.home]), open_q) == []


def test_fingers_through_the_board_are_found(runner) -> None:
    pose = runner.scene.config.board_pose
    q = _hand_at(runner, "e5", pose.z - 0.01)  # 1 cm below the board's top, on an empty square
    found = runner.checker.check("descend", np.array([runner.home, q]), 0.0, stride=5)
    assert found and all(isinstance(c, Collision) for c in found)
    deepest = max(found, key=lambda c: c.depth)
    assert deepest.depth > 0.005 and deepest.fraction == 1.0  # the last sample is always checked
    assert deepest.segment == "descend" and deepest.to_dict()["depth_mm"] > 5.0
    assert len({(c.geom1, c.geom2) for c in found}) == len(found)  # one per geom pair


def test_the_grasped_piece_is_ignored_or_taken_away(runner) -> None:
    pose = runner.scene.config.board_pose
    q = _hand_at(runner, "e7", pose.z + grasp_geometry.grasp_height(chess.PAWN))
    closed = np.array([q])
    assert runner.checker.check("grasp", closed, 0.0)  # closed fingers inside the pawn
    assert runner.checker.check("grasp", closed, 0.0, ignore_pieces=("pe7",)) == []
    assert runner.checker.check("grasp", closed, 0.0, overrides={"pe7": None}) == []
    # Open on the pawn's grip band, as a grasp starts: nothing touches.
    assert runner.checker.check("grasp", closed, config.GRIPPER_OPEN_WIDTH / 2) == []
