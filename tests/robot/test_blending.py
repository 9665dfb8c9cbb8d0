"""Tests of twin.robot.blending: transits that flow into and out of a chain's free lines."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.robot import blending
from twin.robot.arm_planner import PlannedChain
from twin.robot.blending import blend_speed, entry_line, exit_line, junction
from twin.robot.move import execute_move, plan_chains, summary
from twin.robot.registry import PieceRegistry
from twin.robot.trajectory import JointLimits, JointPath, Trajectory, limit_ratios, path_state
from twin.robot.waypoints import Grip
from twin.robot.world_model import WorldModel

EPS = 1e-6


@pytest.fixture(scope="module")
def slide_plan(make_runner):
    """A runner at the start position and the plan of e2e4 (one chain)."""
    runner = make_runner()
    board = chess.Board()
    planned = plan_chains(runner, board, chess.Move.from_uci("e2e4"),
                          PieceRegistry.from_scene(runner.scene), WorldModel.oracle(runner.scene))
    return runner, planned[0][0]


def test_the_blend_speed_is_a_fraction_of_what_the_line_allows() -> None:
    limits = JointLimits.panda(1.0)
    s = np.linspace(0.0, 0.1, 26)
    path = JointPath(s, np.outer(s, np.full(7, 5.0)))  # 5 rad per m on every joint
    speed = blend_speed(path, limits)
    allowed = min(float(np.min(limits.velocity / 5.0)),
                  float(np.sqrt(np.min(limits.acceleration / 5.0) * 0.1)))
    assert speed == pytest.approx(blending.BLEND_FRACTION * allowed, rel=1e-3)
    short = JointPath(s * 0.1, np.outer(s * 0.1, np.full(7, 5.0)))  # 1 cm: at rest
    assert blend_speed(short, limits) == 0.0


def test_a_chain_is_entered_and_left_by_its_free_lines(slide_plan) -> None:
    _, planned = slide_plan
    first, last = entry_line(planned), exit_line(planned)
    assert first is planned.items[0] and first.line.label == "descend"
    assert last is planned.items[-1] and last.line.label == "lift"
    no_lift = PlannedChain(planned.chain, planned.items[:-1], 0)
    assert isinstance(no_lift.items[-1], Grip) and exit_line(no_lift) is None


def test_a_junction_meets_the_lines_in_position_velocity_and_acceleration(slide_plan) -> None:
    runner, planned = slide_plan
    dt = runner.executor.dt
    into = junction(runner.home, planned, runner.limits, dt, runner.bounds)
    first = entry_line(planned)
    assert into.exit_speed == 0.0 and into.entry_speed == pytest.approx(
        blend_speed(first.path, runner.limits))
    q, qd, qdd = path_state(first.path.spline(), 0.0, into.entry_speed, first.path.q[0])
    t = into.transit
    assert np.allclose(t.q[-1], q) and np.allclose(t.qd[-1], qd) and np.allclose(t.qdd[-1], qdd)
    assert np.allclose(t.q[0], runner.home) and not t.qd[0].any()
    assert np.abs(t.qd[-1]).max() > 0.01  # arriving moving
    assert max(limit_ratios(t, runner.limits).values()) <= 1.0 + EPS
    home = junction(planned, runner.home, runner.limits, dt, runner.bounds)
    assert home.exit_speed > 0.0 and home.entry_speed == 0.0
    assert not home.transit.qd[-1].any()
    # Faster than the same transits between rest states.
    rest_in = junction(runner.home, planned, runner.limits, dt, runner.bounds, entry_speed=0.0)
    assert rest_in.transit.duration > into.transit.duration


def test_a_junction_out_of_range_falls_back_to_rest(slide_plan) -> None:
    runner, planned = slide_plan
    q_in = planned.q_start
    # A range that ends exactly at the ends of the transit leaves a moving arrival no room.
    lo = np.minimum(runner.home, q_in) - blending.RANGE_MARGIN
    hi = np.maximum(runner.home, q_in) + blending.RANGE_MARGIN
    fallback = junction(runner.home, planned, runner.limits, runner.executor.dt, (lo, hi))
    assert fallback.entry_speed == 0.0 and not fallback.transit.qd[-1].any()


@pytest.mark.slow
def test_a_move_flows_through_its_junctions_within_the_limits(make_runner, monkeypatch) -> None:
    runner = make_runner()
    executed: list[Trajectory] = []
    run = runner.executor.run
    monkeypatch.setattr(runner.executor, "run", lambda traj: executed.append(traj) or run(traj))
    report = execute_move(runner, chess.Board(), "e2e4")
    assert report.success, summary(report)
    moving_ends = [k for k, t in enumerate(executed[:-1]) if np.abs(t.qd[-1]).max() > 1e-6]
    assert len(moving_ends) == 2  # into the descent, out of the lift into the way home
    for k in moving_ends:  # the next trajectory starts where and how the last one ended
        a, b = executed[k], executed[k + 1]
        assert np.allclose(a.q[-1], b.q[0]) and np.allclose(a.qd[-1], b.qd[0])
        assert np.allclose(a.qdd[-1], b.qdd[0])
    whole = Trajectory(runner.executor.dt,
                       *(np.concatenate([t.__dict__[f][1 if k else 0:]
                                         for k, t in enumerate(executed)])
                         for f in ("q", "qd", "qdd")))
    assert max(limit_ratios(whole, runner.limits).values()) <= 1.0 + EPS
    assert np.abs(runner.executor.arm_q() - runner.home).max() < 0.01
