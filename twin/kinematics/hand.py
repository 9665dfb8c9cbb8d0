"""Inverse kinematics of the hand pointing straight down, with mink, for many nearby targets.

:func:`twin.kinematics.ik.solve_site_pose` builds its tasks for one target; the motion solves
hundreds of nearby targets along Cartesian lines, each warm-started from the last solution, so
:class:`HandIK` keeps one mink configuration and its tasks: a frame task on the TCP site (the
hand pointing down, the fingers closing along a given yaw), a posture task and the joint limits
(kept :data:`LIMIT_CLEARANCE` away). Far from the target both tasks are weighed; near it the frame
task becomes a hard constraint and the posture (the seed, or the previous sample of a line)
acts in its null space only, so solutions are exact and lines move the arm as little as possible.
:meth:`HandIK.self_collision` checks a solution for links of the arm coming too close. The model
is the robot-only kinematic model (:func:`twin.kinematics.model.kinematic_model`, a private
copy), whose world frame is the scene's; collisions with the board and the pieces are checked on
the full scene by the robot package. The loop is the shared mink core of :mod:`twin.kinematics.ik`.
"""

from __future__ import annotations

import copy
import math

import mink
import mujoco
import numpy as np

from twin import config
from twin.assets import robot
from twin.core import motion_config
from twin.core.transforms import make_transform
from twin.kinematics.errors import UnreachablePoseError
from twin.kinematics.ik import QP_SOLVER, converge, frame_task, joint_limits
from twin.kinematics.model import kinematic_model

#: Number of arm joints.
ARM_DOF = 7
#: How far (rad) the solutions stay from the joint limits: near the robot the arm works close to
#: them, and a joint resting exactly on its limit would fight MuJoCo's limit constraint.
LIMIT_CLEARANCE = 0.01
#: Closest distance (m) two links of the arm may come to each other in a solution.
SELF_COLLISION_DISTANCE = 0.005
#: Iterations without progress after which a solve gives up (:func:`twin.kinematics.ik.converge`).
#: Reachable targets converge steadily (in under 30 iterations from any of the planner's seeds);
#: an unreachable one stalls within some 20 iterations at a constant error and would otherwise
#: spend the whole budget, which made up most of the planning time.
STALL_PATIENCE = 15
#: Position error (m) and rotation error (rad) below which the frame task becomes a constraint.
_HARD_RADIUS = 0.02
_HARD_ANGLE = 0.2


def hand_down_rotation(yaw: float) -> np.ndarray:
    """Return the TCP frame's rotation with the hand pointing down, closing along a yaw.

    The TCP site's z axis runs along the fingers (here straight down) and its y axis along the
    fingers' closing direction (here at ``yaw`` from the world's +x in the horizontal plane).
    """
    c, s = math.cos(yaw), math.sin(yaw)
    # Columns x = y cross z, y, z (the cross product written out: it is on the IK's hot path).
    return np.array([[-s, c, 0.0], [c, s, 0.0], [0.0, 0.0, -1.0]])


class HandIK:
    """Differential IK of the TCP site, warm-started, with a posture and the joint limits.

    Args:
        model: A robot-only model (default: :func:`twin.kinematics.model.kinematic_model`).
        site: The frame to place (default: the TCP site).
        posture: Preferred 7 arm joint angles.
        posture_cost: Weight of the posture task.
        dt: Integration step of the differential IK.
    """

    def __init__(
        self,
        model: mujoco.MjModel | None = None,
        *,
        site: str = robot.TCP_SITE,
        posture: tuple[float, ...] = motion_config.NOMINAL_ARM_QPOS,
        posture_cost: float = motion_config.POSTURE_COST,
        dt: float = 0.1,
    ) -> None:
        # A private copy: its collision margins are widened for the self-collision check.
        self.model = copy.copy(model if model is not None else kinematic_model())
        self.model.geom_margin[:] = SELF_COLLISION_DISTANCE
        self.site = site
        self.dt = dt
        self._q = np.zeros(self.model.nq)
        self._q[:ARM_DOF] = posture
        self._q[ARM_DOF:] = config.GRIPPER_OPEN_WIDTH / 2  # fingers open
        fingers = {self.model.body(n).id for n in ("left_finger", "right_finger")}
        self._finger_geoms = {g for g in range(self.model.ngeom)
                              if self.model.geom_bodyid[g] in fingers}
        self.configuration = mink.Configuration(self.model, q=self._q.copy())
        self.frame = frame_task(site)
        self.posture = mink.PostureTask(self.model, cost=posture_cost)
        self.posture.set_target(self._q.copy())
        self.limits = joint_limits(self.model, LIMIT_CLEARANCE)
        self._data = mujoco.MjData(self.model)

    @property
    def nominal(self) -> np.ndarray:
        """The posture the solver prefers (7 arm joint angles)."""
        return self._q[:ARM_DOF].copy()

    def solve(
        self,
        position: np.ndarray,
        yaw: float,
        seed: np.ndarray | None = None,
        *,
        posture: np.ndarray | None = None,
        position_tolerance: float = 2e-5,
        rotation_tolerance: float = 2e-4,
        max_iterations: int = 300,
        patience: int | None = STALL_PATIENCE,
    ) -> np.ndarray:
        """Return the 7 arm joint angles that put the TCP at a position, pointing down.

        Args:
            position: World position of the TCP (m).
            yaw: Direction of the fingers' closing axis (rad, from the world's +x).
            seed: Arm joint angles to start from (default: the posture).
            posture: Arm joint angles the posture task pulls towards for this solve (default:
                the solver's posture). Following a line, the previous sample's solution makes
                the null-space motion minimal, so the joint path stays smooth.
            position_tolerance: Success threshold on the position error (m).
            rotation_tolerance: Success threshold on the rotation error (rad).
            max_iterations: Iteration budget.
            patience: Iterations without progress after which the solve gives up (None: use
                the whole budget).

        Raises:
            UnreachablePoseError: If the tolerances are not met within the budget (or the solve
                stalls).
        """
        target = make_transform(hand_down_rotation(yaw), np.asarray(position, dtype=float))
        self.frame.set_target(mink.SE3.from_matrix(target))
        q = self._q.copy()
        if seed is not None:
            q[:ARM_DOF] = seed
        self.configuration.update(q)
        target_posture = self._q.copy()
        if posture is not None:
            target_posture[:ARM_DOF] = posture
        self.posture.set_target(target_posture)

        def step(pos_err: float, rot_err: float) -> np.ndarray:
            velocity = self._step(pos_err < _HARD_RADIUS and rot_err < _HARD_ANGLE)
            if velocity is None:  # the frame constraint is infeasible here: the frame alone
                velocity = mink.solve_ik(self.configuration, [self.frame], self.dt, QP_SOLVER,
                                         damping=1e-4, limits=self.limits)
            return velocity

        def converged(pos_err: float, rot_err: float) -> bool:
            return pos_err < position_tolerance and rot_err < rotation_tolerance

        iterations, pos_err, rot_err = converge(self.configuration, self.frame, step, self.dt,
                                                converged, max_iterations, patience)
        if iterations is not None:
            return self.configuration.q[:ARM_DOF].copy()
        raise UnreachablePoseError(
            f"the hand cannot point down at {np.round(position, 4).tolist()} (yaw "
            f"{math.degrees(yaw):.0f} deg): {pos_err * 1000:.1f} mm / "
            f"{math.degrees(rot_err):.2f} deg away, not converging within {max_iterations} iterations"
        )

    def _step(self, hard: bool) -> np.ndarray | None:
        """Return one differential IK velocity; None if the hard frame constraint is infeasible.

        Far from the target, the frame and posture tasks are weighed against each other. Near
        it, the frame task becomes a constraint and the posture acts in its null space only, so
        the solution converges onto the target exactly instead of settling where the posture's
        pull balances the frame's.
        """
        if not hard:
            return mink.solve_ik(self.configuration, [self.frame, self.posture], self.dt,
                                 QP_SOLVER, damping=1e-4, limits=self.limits)
        try:
            return mink.solve_ik(self.configuration, [self.posture], self.dt, QP_SOLVER,
                                 damping=1e-4, limits=self.limits, constraints=[self.frame])
        except mink.NoSolutionFound:
            return None

    def self_collision(self, arm_q: np.ndarray) -> str | None:
        """Return the bodies of the arm that come within
        :data:`SELF_COLLISION_DISTANCE` of each other at a configuration, or None."""
        d = self._data
        d.qpos[:] = self._q
        d.qpos[:ARM_DOF] = arm_q
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_collision(self.model, d)
        m = self.model
        for c in d.contact[: d.ncon]:
            if c.geom1 in self._finger_geoms and c.geom2 in self._finger_geoms:
                continue
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            if m.body_parentid[b1] == b2 or m.body_parentid[b2] == b1:
                continue  # jointed neighbours (MuJoCo does not filter the base's child)
            return f"{m.body(b1).name} and {m.body(b2).name}"
        return None

    def site_pose(self, arm_q: np.ndarray, site: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Return the world (position, rotation) of a site for arm joint angles."""
        self._data.qpos[:] = self._q
        self._data.qpos[:ARM_DOF] = arm_q
        mujoco.mj_kinematics(self.model, self._data)
        s = self._data.site(site or self.site)
        return s.xpos.copy(), s.xmat.reshape(3, 3).copy()
