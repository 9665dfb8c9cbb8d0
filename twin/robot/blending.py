"""Where a joint-space transit meets a Cartesian line, the arm flows through instead of stopping.

A chain (:mod:`twin.robot.arm_planner`) begins with a line in free space (the descent onto the
piece, or an approach line before it) and usually ends with one (the lift after the release, or
a retreat line). Stopping at rest where the transit before such a line ends, and again where the
transit after it starts, costs a deceleration and an acceleration each, a large part of a move.
Instead, the transit arrives at the line's first point moving along the line at the line's
*blend speed* (:func:`blend_speed`), and the line leaves at it into the next transit: the joint
velocities and accelerations agree where the two meet (:func:`twin.robot.trajectory.path_state`),
so the reference stays continuous and within the limits. The lines themselves are unchanged:
the hand still points down and comes straight down onto the piece, and still stops on it before
the gripper acts, where the blend speed plays no part; only the free ends of the line are
entered or left moving.

A blended transit may overshoot its ends in some joint (a rest-to-rest one cannot); when it
would leave the joint range, the junction falls back to stopping (:func:`junction`). The
planner's collision check (:func:`twin.robot.move.collision_penalty`) and the runner
(:class:`twin.robot.runner.MotionRunner`) compute the same junctions from the same plans, so
the transit that was checked is the transit that runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from twin.robot.arm_planner import PlannedChain, PlannedLine
from twin.robot.trajectory import JointLimits, JointPath, Trajectory, joint_move, path_state
from twin.robot.waypoints import Grip

#: Fraction of a line's own speed limit (:func:`blend_speed`) at which a transit enters or
#: leaves it, twin default: well inside what the line's timing can absorb.
BLEND_FRACTION = 0.7
#: Lines shorter than this (m) are entered and left at rest.
MIN_BLEND_LENGTH = 0.02
#: How far (rad) a blended transit must stay inside the joint range.
RANGE_MARGIN = 0.002


def blend_speed(path: JointPath, limits: JointLimits) -> float:
    """Return the path speed (m/s) at which a transit enters or leaves a free line.

    :data:`BLEND_FRACTION` of the smaller of the line's first-order speed limit (the Cartesian
    limit and each joint's velocity limit through the largest ``|dq/ds|`` on the line) and
    ``sqrt(a L)``, with ``a`` the path acceleration the joints allow in the same way and ``L``
    the line's length: at that speed the line can still stop within a small part of its length.
    0 for lines shorter than :data:`MIN_BLEND_LENGTH`.
    """
    if len(path.s) < 3 or path.length < MIN_BLEND_LENGTH:
        return 0.0
    spline = path.spline()
    s = np.linspace(0.0, path.length, 40)
    d1 = np.abs(spline(s, 1)).max(axis=0) + 1e-9
    speed = min(limits.cartesian_speed, float(np.min(limits.velocity / d1)))
    accel = float(np.min(limits.acceleration / d1))
    return BLEND_FRACTION * min(speed, math.sqrt(accel * path.length))


def entry_line(planned: PlannedChain) -> PlannedLine | None:
    """Return the chain's first line if it comes before any grip (it can be entered moving)."""
    first = planned.items[0]
    return first if isinstance(first, PlannedLine) else None


def exit_line(planned: PlannedChain) -> PlannedLine | None:
    """Return the chain's last line if it comes after its last grip (it can be left moving)."""
    last = planned.items[-1]
    if not isinstance(last, PlannedLine):
        return None
    if not any(isinstance(i, Grip) for i in planned.items):
        return None
    return last


@dataclass(frozen=True)
class Junction:
    """The transit between two chains (or a chain and a configuration at rest).

    Attributes:
        transit: The joint-space trajectory.
        exit_speed: Path speed at which the line before it is left (0: it ends at rest).
        entry_speed: Path speed at which the line after it is entered (0: from rest).
    """

    transit: Trajectory
    exit_speed: float
    entry_speed: float


End = PlannedChain | np.ndarray


def junction(before: End, after: End, limits: JointLimits, dt: float,
             bounds: tuple[np.ndarray, np.ndarray], *, exit_speed: float | None = None,
             entry_speed: float | None = None) -> Junction:
    """Return the transit from ``before`` to ``after``, blended where it can be.

    Args:
        before: The chain the transit leaves (from the end of its last line), or a
            configuration at rest.
        after: The chain the transit enters (at its first line), or a configuration to stop at.
        limits: Joint limits.
        dt: Sampling period (s).
        bounds: The arm's joint range (lower, upper).
        exit_speed: The speed the line before is left at, when already decided (the arm may be
            moving along it already): it is then kept (default: its :func:`blend_speed`).
        entry_speed: Override of the entry speed (0: enter the line from rest).

    Raises:
        RuntimeError: If not even a transit between rest states is found.
    """
    out_line = exit_line(before) if isinstance(before, PlannedChain) else None
    in_line = entry_line(after) if isinstance(after, PlannedChain) else None
    q_out = out_line.path.q[-1] if out_line else (
        before.q_end if isinstance(before, PlannedChain) else np.asarray(before, dtype=float))
    q_in = in_line.path.q[0] if in_line else (
        after.q_start if isinstance(after, PlannedChain) else np.asarray(after, dtype=float))
    w_out = exit_speed if exit_speed is not None else (
        blend_speed(out_line.path, limits) if out_line else 0.0)
    w_in = entry_speed if entry_speed is not None else (
        blend_speed(in_line.path, limits) if in_line else 0.0)
    lo, hi = bounds
    inner = (np.asarray(lo) + RANGE_MARGIN, np.asarray(hi) - RANGE_MARGIN)
    tries = [(w_out, w_in), (w_out, 0.0)]
    if exit_speed is None:
        tries.append((0.0, 0.0))
    last_error: RuntimeError | None = None
    seen = set()
    for wo, wi in tries:
        if (wo, wi) in seen:
            continue
        seen.add((wo, wi))
        v0 = a0 = v1 = a1 = None
        if wo > 0.0:
            _, v0, a0 = path_state(out_line.path.spline(), out_line.path.length, wo)
        if wi > 0.0:
            _, v1, a1 = path_state(in_line.path.spline(), 0.0, wi)
        moving = wo > 0.0 or wi > 0.0
        try:
            traj = joint_move(q_out, q_in, limits, dt, v0=v0, a0=a0, v1=v1, a1=a1,
                              bounds=inner if moving else None)
        except RuntimeError as exc:
            last_error = exc
            continue
        return Junction(traj, wo, wi)
    raise last_error or RuntimeError("no transit")
