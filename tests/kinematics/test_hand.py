"""The hand pointing down, warm-started, with the self-collision check (twin.kinematics.hand)."""

import math

import numpy as np
import pytest

from twin.kinematics.errors import UnreachablePoseError
from twin.kinematics.hand import ARM_DOF, LIMIT_CLEARANCE, HandIK, hand_down_rotation


@pytest.fixture(scope="module")
def ik() -> HandIK:
    return HandIK()


def test_the_tcp_reaches_a_board_target_pointing_down_within_the_limits(ik):
    target, yaw = np.array([0.05, 0.35, 0.12]), 0.3
    q = ik.solve(target, yaw)
    position, rotation = ik.site_pose(q)
    assert np.linalg.norm(position - target) < 2e-5
    assert np.allclose(rotation, hand_down_rotation(yaw), atol=2e-4)
    lower, upper = ik.model.jnt_range[:ARM_DOF].T
    assert np.all(q >= lower + LIMIT_CLEARANCE - 1e-6)
    assert np.all(q <= upper - LIMIT_CLEARANCE + 1e-6)
    assert ik.self_collision(q) is None


def test_a_warm_start_gives_a_nearby_solution_for_a_nearby_target(ik):
    q0 = ik.solve(np.array([0.0, 0.40, 0.10]), 0.0)
    q1 = ik.solve(np.array([0.002, 0.40, 0.10]), 0.0, seed=q0, posture=q0)
    assert np.abs(q1 - q0).max() < 0.05


def test_hand_down_rotation_closes_along_the_yaw():
    yaw = 0.7
    R = hand_down_rotation(yaw)
    assert np.allclose(R[:, 1], [math.cos(yaw), math.sin(yaw), 0.0])
    assert np.allclose(R[:, 2], [0.0, 0.0, -1.0])
    assert math.isclose(np.linalg.det(R), 1.0)


def test_a_target_out_of_reach_is_a_typed_error(ik):
    with pytest.raises(UnreachablePoseError, match="cannot point down"):
        ik.solve(np.array([0.0, 2.0, 0.1]), 0.0, max_iterations=30)



def test_an_unreachable_target_stalls_and_gives_up_early(ik, monkeypatch):
    calls = []
    original_step = ik._step
    monkeypatch.setattr(ik, "_step", lambda hard: calls.append(hard) or original_step(hard))
    with pytest.raises(UnreachablePoseError):
        ik.solve(np.array([0.0, 2.0, 0.1]), 0.0, max_iterations=300)
    assert 0 < len(calls) < 100  # stalled, far short of the budget
    calls.clear()
    with pytest.raises(UnreachablePoseError):
        ik.solve(np.array([0.0, 2.0, 0.1]), 0.0, max_iterations=300, patience=None)
    assert len(calls) == 300  # without patience the whole budget is spent
