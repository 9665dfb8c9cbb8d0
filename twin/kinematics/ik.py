"""Inverse kinematics of the arm with mink: the shared core, and a frame (site) to a target pose.

Every mink solve of the twin is the same loop: a frame task on a site, a posture task that keeps
the arm near a comfortable configuration, the joint limits, and mink's differential IK integrated
until the frame reaches its target or the iteration budget runs out. :func:`frame_task`,
:func:`joint_limits` and :func:`converge` are that core; :func:`solve_site_pose` uses it for one
target (the view IK of :mod:`twin.kinematics.views`), :class:`twin.kinematics.hand.HandIK` for
many nearby ones. A target the arm cannot reach is an :class:`UnreachablePoseError`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from twin.kinematics.errors import UnreachablePoseError

#: The quadratic-program solver behind mink's differential IK.
QP_SOLVER = "daqp"
#: A solve makes progress while an error drops below this fraction of its best value so far.
STALL_IMPROVEMENT = 0.99


@dataclass(frozen=True)
class IKResult:
    """A solved configuration.

    Attributes:
        qpos: The model's full qpos at the solution.
        position_error: Distance of the frame to its target (m).
        rotation_error: Angle between the frame's and the target's orientations (rad).
        iterations: Iterations used.
    """

    qpos: np.ndarray
    position_error: float
    rotation_error: float
    iterations: int


def frame_task(site: str, orientation_cost: float = 1.0) -> mink.FrameTask:
    """Return a frame task on a site (position cost 1, the given orientation cost)."""
    return mink.FrameTask(site, "site", position_cost=1.0, orientation_cost=orientation_cost)


def joint_limits(model: mujoco.MjModel, clearance: float = 0.0) -> list[mink.ConfigurationLimit]:
    """Return the joint limits of a model, kept ``clearance`` (rad or m) away."""
    return [mink.ConfigurationLimit(model, min_distance_from_limits=clearance)]


def frame_error(frame: mink.FrameTask, configuration: mink.Configuration) -> tuple[float, float]:
    """Return the (position (m), rotation (rad)) error of a frame task at a configuration."""
    error = frame.compute_error(configuration)
    return float(np.linalg.norm(error[:3])), float(np.linalg.norm(error[3:]))


def converge(
    configuration: mink.Configuration,
    frame: mink.FrameTask,
    step: Callable[[float, float], np.ndarray],
    dt: float,
    converged: Callable[[float, float], bool],
    max_iterations: int,
    patience: int | None = None,
) -> tuple[int | None, float, float]:
    """Integrate differential IK velocities until a frame task has converged.

    With ``patience``, a solve that stalls gives up early: when for that many iterations in a
    row neither the position nor the rotation error has dropped below
    :data:`STALL_IMPROVEMENT` of its best value so far (the frame is pressed against a joint
    limit or out of reach; a target in reach converges steadily), it fails as if the budget had
    run out.

    Args:
        configuration: The configuration, integrated in place.
        frame: The frame task whose error decides convergence.
        step: Returns the next velocity from the last (position, rotation) error (both
            infinite before the first step).
        dt: Integration step.
        converged: Tells from the (position, rotation) error whether the frame is there.
        max_iterations: Iteration budget.
        patience: Iterations without progress after which the solve fails (None: never).

    Returns:
        (iterations used, or None if the budget ran out or the solve stalled; position error;
        rotation error).
    """
    pos_err = rot_err = math.inf
    best_pos = best_rot = math.inf
    stalled = 0
    for iteration in range(1, max_iterations + 1):
        velocity = step(pos_err, rot_err)
        configuration.integrate_inplace(velocity, dt)
        pos_err, rot_err = frame_error(frame, configuration)
        if converged(pos_err, rot_err):
            return iteration, pos_err, rot_err
        if patience is None:
            continue
        if pos_err < STALL_IMPROVEMENT * best_pos or rot_err < STALL_IMPROVEMENT * best_rot:
            stalled = 0
        else:
            stalled += 1
            if stalled >= patience:
                break
        best_pos, best_rot = min(best_pos, pos_err), min(best_rot, rot_err)
    return None, pos_err, rot_err


def solve_site_pose(
    model: mujoco.MjModel,
    site: str,
    target: np.ndarray,
    q0: np.ndarray,
    *,
    posture: np.ndarray | None = None,
    posture_cost: float = 1e-3,
    orientation_cost: float = 1.0,
    position_tolerance: float = 1e-4,
    rotation_tolerance: float = 1e-3,
    max_iterations: int = 500,
    dt: float = 0.05,
) -> IKResult:
    """Move a site to a target pose.

    Args:
        model: A model of the robot (free joints, if any, are frozen by their zero velocity
            limits only if the caller adds them; use a robot-only model).
        site: The site's name.
        target: 4x4 world pose of the site's frame.
        q0: Initial full qpos.
        posture: Preferred qpos for the posture task (default ``q0``).
        posture_cost: Weight of the posture task.
        orientation_cost: Weight of the orientation part of the frame task (0: position only).
        position_tolerance: Success threshold on the position error (m).
        rotation_tolerance: Success threshold on the rotation error (rad).
        max_iterations: Iteration budget.
        dt: Integration step of the differential IK.

    Returns:
        The solution.

    Raises:
        UnreachablePoseError: If the tolerances are not met within the budget.
    """
    configuration = mink.Configuration(model, q=np.asarray(q0, dtype=float).copy())
    frame = frame_task(site, orientation_cost)
    frame.set_target(mink.SE3.from_matrix(np.asarray(target, dtype=float)))
    rest = mink.PostureTask(model, cost=posture_cost)
    rest.set_target(np.asarray(q0 if posture is None else posture, dtype=float))
    limits = joint_limits(model)

    def step(pos_err: float, rot_err: float) -> np.ndarray:
        return mink.solve_ik(configuration, [frame, rest], dt, QP_SOLVER, damping=1e-3,
                             limits=limits)

    def converged(pos_err: float, rot_err: float) -> bool:
        return pos_err < position_tolerance and (orientation_cost == 0
                                                 or rot_err < rotation_tolerance)

    iterations, pos_err, rot_err = converge(configuration, frame, step, dt, converged,
                                            max_iterations)
    if iterations is not None:
        return IKResult(configuration.q.copy(), pos_err, rot_err, iterations)
    raise UnreachablePoseError(
        f"site {site!r} cannot reach {np.round(target[:3, 3], 4).tolist()}: "
        f"{pos_err * 1000:.1f} mm / {np.degrees(rot_err):.2f} deg away after {max_iterations} iterations"
    )
