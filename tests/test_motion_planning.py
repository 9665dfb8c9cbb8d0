"""Tests of the motion's pure parts: heights, trajectories, IK lines and waypoints."""

from __future__ import annotations

import math

import chess
import numpy as np
import pytest

from twin import config
from twin.core import grasp_geometry, motion_config, piece_shapes
from twin.core.plan import Step
from twin.kinematics.hand import HandIK, hand_down_rotation
from twin.robot.cartesian import solve_line
from twin.robot.trajectory import JointLimits, JointPath, joint_move, limit_ratios, path_move
from twin.robot.waypoints import Grip, Line, step_chain

P = chess.Piece.from_symbol
S = chess.parse_square
EPS = 1e-6


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_the_pad_grips_the_band_and_clears_the_base(piece_type: int) -> None:
    band = piece_shapes.grip_band(piece_type)
    low, high = grasp_geometry.pad_span(piece_type)
    assert low <= band.z_mid <= high  # the pad covers the band's middle
    assert low >= grasp_geometry.base_disk_top(piece_type)  # above the base disk
    assert grasp_geometry.grasp_height(piece_type) >= band.z_mid - 1e-12
    # Approach and place heights mirror the real robot's 0.095 m descent and slide lift.
    assert grasp_geometry.approach_height(piece_type) - grasp_geometry.grasp_height(piece_type) \
        == pytest.approx(config.GRASP_HEIGHT)
    assert motion_config.SLIDE_LIFT == pytest.approx(0.005)
    # The carried piece clears a king by at least 15 mm.
    assert motion_config.APPROACH_CLEARANCE - config.PIECE_DIMENSIONS[chess.KING][0] > 0.015
    # The fingers stop between the stem and the open width.
    assert 0 < grasp_geometry.stem_opening(piece_type) <= grasp_geometry.expected_opening(piece_type)
    assert grasp_geometry.expected_opening(piece_type) < config.GRIPPER_OPEN_WIDTH / 2


def test_open_fingers_along_the_diagonal_clear_every_neighbour() -> None:
    king = config.PIECE_DIMENSIONS[chess.KING][1] / 2
    for dx, dy in [(1, 0), (0, 1), (1, 1), (-1, 1), (2, 1), (1, 2)]:
        offset = np.array([dx, dy]) * config.SQUARE_SIZE
        for yaw in (motion_config.HAND_YAW, motion_config.HAND_YAW + math.pi / 2):
            assert grasp_geometry.open_finger_clearance(offset, king, yaw) > 0.002
    # Closing along a rank, the open fingers would reach a king on the next file.
    assert grasp_geometry.open_finger_clearance(np.array([0.05, 0.0]), king, 0.0) < 0


def test_joint_moves_respect_the_scaled_limits() -> None:
    rng = np.random.default_rng(0)
    for speed in (1.0, config.SPEED_SCALE):
        limits = JointLimits.panda(speed)
        for _ in range(5):
            q0, q1 = rng.uniform(-1.5, 1.5, size=(2, 7))
            traj = joint_move(q0, q1, limits, 0.002)
            assert np.allclose(traj.q[0], q0) and np.allclose(traj.q[-1], q1)
            assert np.allclose(traj.qd[[0, -1]], 0.0, atol=1e-9)
            ratios = limit_ratios(traj, limits)
            assert max(ratios.values()) <= 1.0 + EPS, ratios
            assert max(ratios.values()) > 0.5  # and uses them (time-optimal)
    slow = joint_move(np.zeros(7), np.ones(7), JointLimits.panda(0.5), 0.002)
    fast = joint_move(np.zeros(7), np.ones(7), JointLimits.panda(1.0), 0.002)
    assert slow.duration > fast.duration * 1.4


def test_limits_are_the_pandas() -> None:
    limits = JointLimits.panda(1.0, margin=1.0)
    assert limits.velocity.tolist() == list(config.JOINT_VELOCITY_LIMITS)
    assert limits.acceleration.tolist() == list(config.JOINT_ACCELERATION_LIMITS)
    assert limits.jerk.tolist() == list(config.JOINT_JERK_LIMITS)
    with pytest.raises(ValueError):
        JointLimits.panda(0.0)


def test_a_cartesian_line_stays_on_the_line_within_the_limits() -> None:
    ik = HandIK()
    yaw = motion_config.HAND_YAW
    start = np.array([0.05, 0.42, 0.13])
    end = np.array([-0.10, 0.50, 0.03])
    q0 = ik.solve(start, yaw)
    path = solve_line(ik, start, end, yaw, q0)
    assert path.length == pytest.approx(np.linalg.norm(end - start))
    limits = JointLimits.panda(1.0)
    traj = path_move(path, limits, 0.002)
    assert max(limit_ratios(traj, limits).values()) <= 1.0 + EPS
    axis = (end - start) / np.linalg.norm(end - start)
    for q in traj.q[::10]:
        pos, rot = ik.site_pose(q)
        off = pos - start
        assert np.linalg.norm(off - off.dot(axis) * axis) < motion_config.LINE_TOLERANCE
        assert rot[:, 2] @ np.array([0, 0, -1.0]) > math.cos(math.radians(0.5))  # pointing down
    assert np.allclose(ik.site_pose(traj.q[-1])[0], end, atol=1e-4)
    assert np.allclose(hand_down_rotation(yaw)[:, 1], [math.cos(yaw), math.sin(yaw), 0])


def test_path_timing_respects_limits_on_a_curved_path() -> None:
    s = np.linspace(0.0, 0.1, 30)
    q = np.outer(s, np.linspace(1, 8, 7)) + 0.02 * np.sin(np.outer(s * 60, np.ones(7)))
    limits = JointLimits.panda(0.6)
    traj = path_move(JointPath(s, q), limits, 0.002)
    assert max(limit_ratios(traj, limits).values()) <= 1.0 + EPS
    assert np.allclose(traj.q[-1], q[-1])


def test_chains_of_every_step_kind() -> None:
    pose = config.BoardPose()
    slide = step_chain(Step("slide", P("P"), S("e2"), S("e4")), "Pe2", pose)
    assert [i.label if isinstance(i, Line) else i.action for i in slide.items] == \
        ["descend", "close", "slide", "set", "open", "lift"]
    hop = step_chain(Step("hop", P("N"), S("g1"), S("f3")), "Ng1", pose)
    assert [i.label if isinstance(i, Line) else i.action for i in hop.items] == \
        ["descend", "close", "lift", "carry", "lower", "open", "lift"]
    remove = step_chain(Step("remove", P("p"), S("d5"), None), "pd5", pose)
    assert isinstance(remove.items[-1], Grip) and remove.items[-1].action == "open"
    drop = remove.items[-2]
    assert isinstance(drop, Line) and drop.label == "carry"
    assert abs(drop.end[0] - config.CAPTURE_BOX_CENTRE[0]) < 0.05
    reserve = step_chain(Step("place_reserve", P("Q"), None, S("b8")), "reserve_Q0", pose,
                         source_xy=np.array(config.RESERVE_CENTRE))
    first = reserve.items[0]
    assert isinstance(first, Line)
    # A reserve piece is grasped on the table and carried at the board's carry height.
    assert first.end[2] == pytest.approx(grasp_geometry.grasp_height(chess.QUEEN))
    assert first.start[2] == pytest.approx(pose.z + grasp_geometry.approach_height(chess.QUEEN))
    as_hop = step_chain(Step("slide", P("Q"), S("d1"), S("d5")), "Qd1", pose, as_hop=True)
    assert as_hop.kind == "hop"
