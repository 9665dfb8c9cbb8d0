"""Tests of twin.robot.cartesian: straight TCP lines as warm-started IK joint paths."""

from __future__ import annotations

import math

import numpy as np
import pytest

from twin.core import motion_config
from twin.kinematics.errors import UnreachablePoseError
from twin.kinematics.hand import hand_down_rotation
from twin.robot.cartesian import limit_margin, solve_line
from twin.robot.trajectory import JointLimits, limit_ratios, path_move

EPS = 1e-6


@pytest.fixture(scope="module")
def ik(planner):
    return planner.ik


def test_a_cartesian_line_stays_on_the_line_within_the_limits(ik) -> None:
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


def test_lines_are_sampled_at_the_spacing(ik) -> None:
    yaw = motion_config.HAND_YAW
    start = np.array([0.0, 0.45, 0.12])
    end = start + np.array([0.0, 0.0, -0.05])
    path = solve_line(ik, start, end, yaw, ik.solve(start, yaw))
    samples = math.ceil(0.05 / motion_config.LINE_SAMPLE_SPACING) + 1
    assert len(path.s) == samples and path.s[0] == 0.0
    assert np.all(np.diff(path.s) <= motion_config.LINE_SAMPLE_SPACING + 1e-12)
    assert limit_margin(ik, path.q[-1]) > 0.0


def test_a_line_out_of_reach_is_refused(ik) -> None:
    yaw = motion_config.HAND_YAW
    start = np.array([0.0, 0.45, 0.12])
    with pytest.raises(UnreachablePoseError):
        solve_line(ik, start, np.array([0.0, 1.30, 0.12]), yaw, ik.solve(start, yaw))


def test_the_limit_margin_is_the_nearest_joint_limit(ik) -> None:
    lo, hi = ik.model.jnt_range[:7, 0], ik.model.jnt_range[:7, 1]
    q = (lo + hi) / 2
    q[3] = hi[3] - 0.01
    assert limit_margin(ik, q) == pytest.approx(0.01)


def test_line_samples_are_seeded_ahead_and_converge_in_about_one_step(ik, monkeypatch) -> None:
    yaw = motion_config.HAND_YAW
    start, end = np.array([0.05, 0.42, 0.13]), np.array([0.05, 0.42, 0.04])
    q0 = ik.solve(start, yaw)
    steps, seeds = [], []
    real_step, real_solve = ik._step, ik.solve
    monkeypatch.setattr(ik, "_step", lambda hard: steps.append(hard) or real_step(hard))
    monkeypatch.setattr(ik, "solve", lambda p, y, seed=None, **k: seeds.append(seed)
                        or real_solve(p, y, seed, **k))
    path = solve_line(ik, start, end, yaw, q0)
    samples = len(path.s) - 1
    assert len(seeds) == samples
    assert np.allclose(seeds[1], 2 * path.q[1] - path.q[0])  # extrapolated from the last two
    assert len(steps) <= 1.3 * samples
    for q, point in zip(path.q, np.linspace(start, end, samples + 1)):
        assert np.linalg.norm(ik.site_pose(q)[0] - point) < 3e-5  # every sample on its point


def test_a_relaxed_line_takes_a_sample_the_strict_ik_stalls_near(ik, monkeypatch) -> None:
    from twin.robot import cartesian

    yaw = motion_config.HAND_YAW
    start = np.array([0.05, 0.42, 0.13])
    end = np.array([0.05, 0.42, 0.05])
    q0 = ik.solve(start, yaw)
    strict = ik.solve
    tolerances = []

    def stalling(point, yaw, seed=None, **kw):  # the strict solve stalls below 9 cm
        tolerances.append(kw.get("position_tolerance"))
        if point[2] < 0.09 and kw.get("position_tolerance") is None:
            raise UnreachablePoseError("1.3 mm away, not converging")
        return strict(point, yaw, seed, **kw)

    monkeypatch.setattr(ik, "solve", stalling)
    with pytest.raises(UnreachablePoseError, match="not converging"):
        solve_line(ik, start, end, yaw, q0)
    path = solve_line(ik, start, end, yaw, q0, relaxed=True)
    assert path.length == pytest.approx(0.08)
    assert cartesian.RELAXED_POSITION_TOLERANCE in tolerances
    position, _ = ik.site_pose(path.q[-1])
    assert np.linalg.norm(position - end) < cartesian.RELAXED_POSITION_TOLERANCE
