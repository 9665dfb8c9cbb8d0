"""Tests of twin.robot.trajectory: ruckig joint moves and path timings within the Panda's limits."""

from __future__ import annotations

import numpy as np
import pytest

from twin import config
from twin.core import motion_config
from twin.robot.trajectory import (
    JointLimits,
    JointPath,
    Trajectory,
    joint_move,
    limit_ratios,
    path_move,
    path_state,
)

EPS = 1e-6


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


def test_the_speed_scale_and_margin_scale_every_limit_alike() -> None:
    full = JointLimits.panda(1.0, margin=1.0)
    scaled = JointLimits.panda(0.5)
    f = 0.5 * motion_config.LIMIT_MARGIN
    assert np.allclose(scaled.velocity, full.velocity * f)
    assert np.allclose(scaled.jerk, full.jerk * f)
    assert scaled.cartesian_speed == pytest.approx(config.CARTESIAN_VELOCITY_LIMIT * f)
    with pytest.raises(ValueError, match="speed"):
        JointLimits.panda(1.5)


def test_path_timing_respects_limits_on_a_curved_path() -> None:
    s = np.linspace(0.0, 0.1, 30)
    q = np.outer(s, np.linspace(1, 8, 7)) + 0.02 * np.sin(np.outer(s * 60, np.ones(7)))
    limits = JointLimits.panda(0.6)
    traj = path_move(JointPath(s, q), limits, 0.002)
    assert max(limit_ratios(traj, limits).values()) <= 1.0 + EPS
    assert np.allclose(traj.q[-1], q[-1])


def test_a_straight_joint_path_is_timed_like_its_joint_move() -> None:
    """Along a straight joint-space line the path timing cannot beat the direct ruckig move."""
    q0, q1 = np.zeros(7), np.full(7, 0.2)
    s = np.linspace(0.0, 0.05, 11)
    path = JointPath(s, q0 + np.outer(s / s[-1], q1 - q0))
    limits = JointLimits(JointLimits.panda(1.0).velocity, JointLimits.panda(1.0).acceleration,
                         JointLimits.panda(1.0).jerk, cartesian_speed=10.0)
    timed = path_move(path, limits, 0.002)
    direct = joint_move(q0, q1, limits, 0.002)
    assert timed.duration >= direct.duration - 0.002
    assert timed.duration < direct.duration * 1.5  # and is not much slower
    # The TCP speed limit (m/s along s) binds when it is low: 5 cm at 0.05 m/s takes >= 1 s.
    crawl = JointLimits(limits.velocity, limits.acceleration, limits.jerk, cartesian_speed=0.05)
    assert path_move(path, crawl, 0.002).duration >= 1.0


def test_holds_and_empty_moves_stay_at_rest() -> None:
    q = np.arange(7) * 0.1
    hold = Trajectory.hold(q, 0.1, 0.002)
    assert len(hold.q) == 51 and hold.duration == pytest.approx(0.1)
    assert np.all(hold.q == q) and not hold.qd.any() and not hold.qdd.any()
    same = joint_move(q, q + 1e-12, JointLimits.panda(1.0), 0.002)
    assert same.duration == 0.0 and np.allclose(same.q[-1], q)
    dot = path_move(JointPath(np.array([0.0]), q[None]), JointLimits.panda(1.0), 0.002)
    assert dot.duration == 0.0
    assert limit_ratios(dot, JointLimits.panda(1.0))["jerk"] == 0.0


def test_a_joint_move_from_and_to_a_moving_state() -> None:
    limits = JointLimits.panda(1.0)
    q0, q1 = np.zeros(7), np.full(7, 0.5)
    v0, v1 = np.full(7, 0.3), np.full(7, 0.4)
    traj = joint_move(q0, q1, limits, 0.002, v0=v0, v1=v1)
    assert np.allclose(traj.qd[0], v0, atol=1e-9) and np.allclose(traj.qd[-1], v1)
    assert np.allclose(traj.q[-1], q1)
    assert max(limit_ratios(traj, limits).values()) <= 1.0 + EPS
    # Arriving moving is faster than stopping there.
    assert traj.duration < joint_move(q0, q1, limits, 0.002).duration
    # Leaving backwards overshoots the start: refused by a joint range that ends at it.
    back = -np.full(7, 1.0)
    with pytest.raises(RuntimeError, match="joint range"):
        joint_move(q0, q1, limits, 0.002, v0=back, bounds=(np.full(7, -0.01), np.full(7, 1.0)))
    assert joint_move(q0, q1, limits, 0.002, v0=back, bounds=(np.full(7, -1.0), np.ones(7)))


def test_a_path_entered_and_left_moving_keeps_the_limits() -> None:
    s = np.linspace(0.0, 0.1, 26)
    q = np.outer(s, np.linspace(1, 4, 7))
    path = JointPath(s, q)
    limits = JointLimits.panda(1.0)
    rest = path_move(path, limits, 0.002)
    spline = path.spline()
    moving = path_move(path, limits, 0.002, start_speed=0.2, end_speed=0.15)
    q0, v0, a0 = path_state(spline, 0.0, 0.2)
    assert np.allclose(moving.q[0], q0) and np.allclose(moving.qd[0], v0)
    assert np.allclose(moving.qdd[0], a0)
    _, v1, _ = path_state(spline, path.length, 0.15)
    assert np.allclose(moving.qd[-1], v1) and np.allclose(moving.q[-1], q[-1])
    assert np.allclose(v0, spline(0.0, 1) * 0.2)
    assert max(limit_ratios(moving, limits).values()) <= 1.0 + EPS
    assert moving.duration < rest.duration
    with pytest.raises(RuntimeError):  # far too fast to stop within 10 cm
        path_move(path, limits, 0.002, start_speed=5.0)
    with pytest.raises(RuntimeError):
        path_move(JointPath(np.array([0.0]), q[:1]), limits, 0.002, start_speed=0.1)
