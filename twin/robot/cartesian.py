"""Straight Cartesian lines of the TCP as joint paths: dense, warm-started IK along the line.

A line from ``start`` to ``end`` (the hand pointing down at a fixed yaw) is sampled at least every
:data:`~twin.core.motion_config.LINE_SAMPLE_SPACING`; each sample is solved by :class:`HandIK`
from the previous sample's solution, so the arm follows one continuous branch. The result is
rejected (:class:`~twin.kinematics.errors.UnreachablePoseError`) when a sample cannot be solved,
when the joints jump between neighbouring samples (a branch switch), when two links of the arm
come within :data:`~twin.kinematics.hand.SELF_COLLISION_DISTANCE` of each other, when a joint
comes closer than a margin to its limit, or when the spline through the samples leaves the line
by more than :data:`~twin.core.motion_config.LINE_TOLERANCE` between samples.
"""

from __future__ import annotations

import math

import numpy as np

from twin.core import motion_config
from twin.kinematics.errors import UnreachablePoseError
from twin.kinematics.hand import ARM_DOF, HandIK
from twin.robot.trajectory import JointPath

#: IK iterations per line sample (warm-started, a sample converges in a few).
LINE_IK_ITERATIONS = 60
#: Largest joint change (rad) allowed between two neighbouring samples of a line.
MAX_JOINT_STEP = 0.12
#: Default smallest distance (rad) of every joint from its limits along a path (the IK keeps
#: :data:`twin.kinematics.hand.LIMIT_CLEARANCE`; this catches solutions that ignored it).
MIN_LIMIT_MARGIN = 0.005
#: A sample the IK does not bring within its strict tolerances (20 um, 0.01 deg) may, when a
#: line is solved ``relaxed``, stand this far from the line (m, rad): the IK near the robot's
#: base stalls a millimetre or two from a point the hand reaches all but exactly (a rook on c1,
#: the hand at 135 deg: 1.3 mm), which no grasp notices.
RELAXED_POSITION_TOLERANCE = 0.0025
RELAXED_ROTATION_TOLERANCE = 0.01


def limit_margin(ik: HandIK, q: np.ndarray) -> float:
    """Return the smallest distance (rad) of the arm's joints from their limits."""
    lo = ik.model.jnt_range[:ARM_DOF, 0]
    hi = ik.model.jnt_range[:ARM_DOF, 1]
    return float(np.min(np.minimum(q - lo, hi - q)))


def solve_line(
    ik: HandIK,
    start: np.ndarray,
    end: np.ndarray,
    yaw: float,
    q_start: np.ndarray,
    *,
    spacing: float = motion_config.LINE_SAMPLE_SPACING,
    tolerance: float = motion_config.LINE_TOLERANCE,
    min_margin: float = MIN_LIMIT_MARGIN,
    relaxed: bool = False,
) -> JointPath:
    """Return the joint path that moves the TCP along a straight line, hand pointing down.

    Args:
        ik: The IK solver.
        start: World start of the TCP (m); ``q_start`` must put the TCP there.
        end: World end of the TCP (m).
        yaw: Closing direction of the fingers (rad).
        q_start: Arm joint angles at the start.
        spacing: Largest distance between IK samples (m).
        tolerance: Largest distance of the TCP from the line between samples (m).
        min_margin: Smallest allowed distance of a joint from its limits (rad).
        relaxed: Accept a sample within :data:`RELAXED_POSITION_TOLERANCE` and
            :data:`RELAXED_ROTATION_TOLERANCE` where the strict solve fails.

    Raises:
        UnreachablePoseError: If the line cannot be followed (see the module docstring).
    """
    start = np.asarray(start, dtype=float)
    end = np.asarray(end, dtype=float)
    length = float(np.linalg.norm(end - start))
    n = max(1, math.ceil(length / spacing))
    fractions = np.linspace(0.0, 1.0, n + 1)
    qs = [np.asarray(q_start, dtype=float)]
    for f in fractions[1:]:
        point = start + f * (end - start)
        # Seeded where the last two samples point (the line bends the joint path only slowly,
        # so a sample converges in about one iteration instead of two), pulled to the last one.
        seed = qs[-1] if len(qs) < 2 else 2.0 * qs[-1] - qs[-2]
        try:
            q = ik.solve(point, yaw, seed, posture=qs[-1], max_iterations=LINE_IK_ITERATIONS)
        except UnreachablePoseError:
            if not relaxed:
                raise
            q = ik.solve(point, yaw, seed, posture=qs[-1], max_iterations=LINE_IK_ITERATIONS,
                         position_tolerance=RELAXED_POSITION_TOLERANCE,
                         rotation_tolerance=RELAXED_ROTATION_TOLERANCE)
        step = float(np.abs(q - qs[-1]).max())
        if step > MAX_JOINT_STEP:
            raise UnreachablePoseError(
                f"the arm cannot follow the line to {np.round(end, 3).tolist()} continuously "
                f"(a joint jumps {step:.2f} rad near {np.round(point, 3).tolist()})")
        touching = ik.self_collision(q)
        if touching is not None:
            raise UnreachablePoseError(
                f"the line to {np.round(end, 3).tolist()} brings the arm's {touching} together "
                f"near {np.round(point, 3).tolist()}")
        margin = limit_margin(ik, q)
        if margin < min_margin:
            raise UnreachablePoseError(
                f"the line to {np.round(end, 3).tolist()} takes a joint to its limit near "
                f"{np.round(point, 3).tolist()}")
        qs.append(q)
    path = JointPath(fractions * length, np.array(qs))
    if length > 0.0 and n > 1:
        _check_between_samples(ik, path, start, end, tolerance)
    return path


def _check_between_samples(ik: HandIK, path: JointPath, start: np.ndarray, end: np.ndarray,
                           tolerance: float) -> None:
    spline = path.spline()
    mids = 0.5 * (path.s[1:] + path.s[:-1])
    axis = (end - start) / np.linalg.norm(end - start)
    for s, q in zip(mids, spline(mids)):
        position, _ = ik.site_pose(q)
        offset = position - start
        distance = float(np.linalg.norm(offset - np.dot(offset, axis) * axis))
        if distance > tolerance:
            raise UnreachablePoseError(
                f"the TCP leaves the line by {distance * 1000:.1f} mm between IK samples")
