"""Tests of twin.robot.arm_planner: joint paths for a whole chain of lines, chosen by a penalty."""

from __future__ import annotations

import math

import chess
import numpy as np
import pytest

from twin import config
from twin.core import grasp_geometry, motion_config
from twin.core.plan import Step
from twin.robot.arm_planner import YAWS, PlannedChain, PlannedLine
from twin.robot.waypoints import Grip, Line, step_chain

HOME = np.array(motion_config.NOMINAL_ARM_QPOS)


@pytest.fixture(scope="module")
def hop_chain():
    return step_chain(Step("hop", chess.Piece.from_symbol("N"), chess.G1, chess.F3), "Ng1",
                      config.BoardPose())


@pytest.fixture(scope="module")
def planned(planner, hop_chain) -> PlannedChain:
    return planner.plan(hop_chain, HOME)


def test_open_fingers_along_the_diagonal_clear_every_neighbour() -> None:
    king = config.PIECE_DIMENSIONS[chess.KING][1] / 2
    for dx, dy in [(1, 0), (0, 1), (1, 1), (-1, 1), (2, 1), (1, 2)]:
        offset = np.array([dx, dy]) * config.SQUARE_SIZE
        for yaw in (motion_config.HAND_YAW, motion_config.HAND_YAW + math.pi / 2):
            assert grasp_geometry.open_finger_clearance(offset, king, yaw) > 0.002
        for yaw in YAWS:  # every yaw the planner tries grips along a diagonal too
            assert grasp_geometry.open_finger_clearance(offset, king, yaw) > 0.002
    # Closing along a rank, the open fingers would reach a king on the next file.
    assert grasp_geometry.open_finger_clearance(np.array([0.05, 0.0]), king, 0.0) < 0


def test_the_yaws_are_the_four_senses_of_the_diagonals() -> None:
    assert len(YAWS) == 4
    steps = np.diff(YAWS)
    assert np.allclose(steps, math.pi / 2)
    assert YAWS[0] == motion_config.HAND_YAW


def test_a_planned_chain_follows_every_line(planner, hop_chain, planned) -> None:
    assert planned.chain is hop_chain and planned.reconfigurations == 0
    lines = [i for i in planned.items if isinstance(i, PlannedLine)]
    grips = [i.action for i in planned.items if isinstance(i, Grip)]
    assert grips == ["close", "open"]
    assert [p.line.label for p in lines] == ["descend", "lift", "carry", "lower", "lift"]
    for p in lines:
        assert np.allclose(planner.ik.site_pose(p.path.q[0])[0], p.line.start, atol=1e-3)
        assert np.allclose(planner.ik.site_pose(p.path.q[-1])[0], p.line.end, atol=1e-3)
    for a, b in zip(lines, lines[1:]):
        assert np.allclose(a.path.q[-1], b.path.q[0], atol=1e-6)  # one continuous branch
    assert np.array_equal(planned.q_start, lines[0].path.q[0])
    assert np.array_equal(planned.q_end, lines[-1].path.q[-1])
    assert len({p.yaw for p in lines}) == 1 and lines[0].yaw in planner.yaws


def test_going_back_up_reuses_the_way_down(planned) -> None:
    lines = [i for i in planned.items if isinstance(i, PlannedLine)]
    lower, lift = lines[3], lines[4]
    assert np.allclose(lift.path.q, lower.path.q[::-1])
    assert np.allclose(lift.path.s, lower.path.length - lower.path.s[::-1])


def test_a_penalty_picks_the_first_plan_without_collisions(planner, hop_chain, planned) -> None:
    seen: list[PlannedChain] = []

    def penalty(plan: PlannedChain) -> float:
        seen.append(plan)
        return 1.0 if len(seen) == 1 else 0.0  # the first plan "collides"

    chosen = planner.plan(hop_chain, HOME, penalty)
    assert len(seen) == 2 and chosen is seen[1]
    assert np.allclose(seen[0].q_start, planned.q_start)  # the first is the plan without one
    first_lines = [i.line for i in seen[0].items if isinstance(i, PlannedLine)]
    chosen_lines = [i.line for i in chosen.items if isinstance(i, PlannedLine)]
    # The second candidate of a start is the same plan with vertical clearance lines added.
    assert [line.label for line in chosen_lines] == ["approach", *[x.label for x in first_lines],
                                                      "retreat"]
    assert all(isinstance(line, Line) for line in chosen_lines)


def test_the_planner_remembers_its_solves_with_the_same_results(hop_chain) -> None:
    from twin.kinematics.errors import UnreachablePoseError
    from twin.robot.arm_planner import ArmPlanner

    planner = ArmPlanner()
    first = planner.plan(hop_chain, HOME)
    solved = len(planner.memo.results)
    assert solved > 0
    calls = []
    solve = planner.ik.solve
    planner.ik.solve = lambda *a, **k: calls.append(a) or solve(*a, **k)
    again = planner.plan(hop_chain, HOME)
    assert calls == [] and planner.memo.hits > 0  # nothing solved a second time
    assert len(again.items) == len(first.items)
    for a, b in zip(first.items, again.items):
        if isinstance(a, PlannedLine):
            assert np.array_equal(a.path.q, b.path.q) and a.yaw == b.yaw
    # A failure is remembered too, and raised again.
    far = np.array([0.0, 2.0, 0.1])
    with pytest.raises(UnreachablePoseError):
        planner.solve_line(far, far + 0.01, 0.0, HOME)
    count = len(calls)
    with pytest.raises(UnreachablePoseError):
        planner.solve_line(far, far + 0.01, 0.0, HOME)
    assert len(calls) == count
    # A different input is solved anew.
    planner.plan(hop_chain, HOME + 0.01)
    assert len(calls) > count
    planner.memo.size = 1  # bounded: full, it starts over
    assert planner.memo.get(("new",), lambda: 1) == 1
    assert list(planner.memo.results) == [("new",)]
