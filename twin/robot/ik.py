"""Inverse kinematics of the arm with mink: a frame (site) to a target pose.

The solver integrates mink's differential IK (a frame task, a posture task that keeps the arm
near a comfortable configuration, joint limits) until the frame reaches the target or the
iteration budget runs out; a target it cannot reach is an :class:`UnreachablePoseError`.
"""

from __future__ import annotations

from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from twin.errors import TwinError


class UnreachablePoseError(TwinError, ValueError):
    """A target pose that the arm cannot reach within tolerance."""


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


def pose_matrix(position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """Return the 4x4 homogeneous transform of a position and a 3x3 rotation."""
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = position
    return T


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
    frame = mink.FrameTask(site, "site", position_cost=1.0, orientation_cost=orientation_cost)
    frame.set_target(mink.SE3.from_matrix(np.asarray(target, dtype=float)))
    rest = mink.PostureTask(model, cost=posture_cost)
    rest.set_target(np.asarray(q0 if posture is None else posture, dtype=float))
    limits = [mink.ConfigurationLimit(model)]
    pos_err = rot_err = np.inf
    for iteration in range(1, max_iterations + 1):
        velocity = mink.solve_ik(configuration, [frame, rest], dt, "daqp", damping=1e-3,
                                 limits=limits)
        configuration.integrate_inplace(velocity, dt)
        error = frame.compute_error(configuration)
        pos_err = float(np.linalg.norm(error[:3]))
        rot_err = float(np.linalg.norm(error[3:]))
        if pos_err < position_tolerance and (orientation_cost == 0 or rot_err < rotation_tolerance):
            return IKResult(configuration.q.copy(), pos_err, rot_err, iteration)
    raise UnreachablePoseError(
        f"site {site!r} cannot reach {np.round(target[:3, 3], 4).tolist()}: "
        f"{pos_err * 1000:.1f} mm / {np.degrees(rot_err):.2f} deg away after {max_iterations} iterations"
    )
