"""The two action modes: from an action to the arm's joint reference and the gripper's command.

Both modes move a joint *reference* the arm's servos track (:class:`twin.envs.physics.TwinPhysics`
interpolates it over the action's physics steps, the velocity fed forward). However far an action
asks, the reference moves no faster than the Panda's joint velocity limits
(:meth:`twin.robot.trajectory.JointLimits.panda`): a far target is approached at the limit, over
several actions, as the real robot's controller refuses a jump.

* ``joint`` (:class:`JointActions`): the action's first 7 entries are joint position targets.
* ``ee_delta`` (:class:`EndEffectorActions`): the action moves the TCP target, the hand
  pointing straight down: (dx, dy, dz) in the world and a change of the fingers' yaw. The
  target is the robot's (where it believes its TCP is, :func:`tcp_pose`); it stays within one
  action's reach (:data:`~twin.envs.spec.MAX_STEP`, :data:`~twin.envs.spec.MAX_YAW_STEP`) of
  the TCP's measured pose, so that an arm held back (by the board, a piece) winds nothing up,
  and inside :data:`WORKSPACE`. It is solved with the project's hand
  IK (:class:`twin.kinematics.hand.HandIK`): warm-started from the last solution with it as the
  posture (the least joint motion), and where that
  stalls (near the robot, low over the board, the elbow comes to its limit) again with the IK's
  own posture, first from the last solution, then from that posture (the arm may then change its
  elbow's arrangement, at the velocity limits). The physical arm adds its absolute positioning
  error (the error model's draw at the board, as in the grasp benchmark): the IK is solved for
  the target plus that error. A target the hand cannot reach pointing down is refused: the
  reference goes on towards the last solution.

The last entry of both is the gripper command: the fraction of the full opening, 0 closing with
the grasp's force limit (:mod:`twin.robot.sim_setup`).
"""

from __future__ import annotations

import math

import numpy as np

from twin import config
from twin.core import motion_config
from twin.envs.spec import MAX_STEP, MAX_YAW_STEP
from twin.kinematics.errors import UnreachablePoseError
from twin.kinematics.hand import HandIK
from twin.robot.trajectory import JointLimits

#: World box (m) the ``ee_delta`` TCP target stays in: over the table around the board, the
#: pads' lower edge no lower than the board's top.
WORKSPACE = (np.array([-0.40, 0.10, config.BoardPose().z + motion_config.PAD_HALF_HEIGHT]),
             np.array([0.40, 0.75, 0.85]))


def tcp_pose(ik: HandIK, arm_q: np.ndarray, arm_error: np.ndarray) -> np.ndarray:
    """Return where the robot believes its TCP is: world (x, y, z, yaw of the closing axis).

    The robot's forward kinematics of its joints; the arm's positioning error is part of the
    truth (the TCP really stands ``arm_error`` further), not of what the robot knows.
    """
    position, R = ik.site_pose(arm_q)
    yaw = math.atan2(R[1, 1], R[0, 1])
    return np.append(position - arm_error, yaw)


class JointActions:
    """``joint`` mode (see the module docstring).

    Args:
        ik: The robot's IK (for the believed TCP of the observations).
        control_dt: Seconds an action holds.
        low, high: The arm actuators' control ranges (7,).
    """

    def __init__(self, ik: HandIK, control_dt: float, low: np.ndarray, high: np.ndarray) -> None:
        self.ik = ik
        self.max_move = JointLimits.panda(1.0).velocity * control_dt
        self.low, self.high = np.asarray(low, dtype=float), np.asarray(high, dtype=float)
        self.reference = np.zeros(7)
        self.arm_error = np.zeros(3)

    def reset(self, arm_q: np.ndarray, arm_error: np.ndarray) -> None:
        """Start an episode with the arm at rest at ``arm_q``."""
        self.reference = np.asarray(arm_q, dtype=float).copy()
        self.measured = self.reference.copy()
        self.arm_error = np.asarray(arm_error, dtype=float)

    def toward(self, goal: np.ndarray) -> np.ndarray:
        """Return the next reference: ``goal`` approached at the joint velocity limits."""
        step = np.clip(np.clip(goal, self.low, self.high) - self.reference, -self.max_move,
                       self.max_move)
        return self.reference + step

    def joint_goal(self, action: np.ndarray) -> np.ndarray:
        """Return the joint goal an action asks for."""
        return action[:7]

    def apply(self, action: np.ndarray, arm_q: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Return (reference before, reference after, gripper gap in m) for an action.

        Args:
            action: The action.
            arm_q: The arm's joint angles now (measured).
        """
        action = np.asarray(action, dtype=float)
        self.measured = np.asarray(arm_q, dtype=float)
        before = self.reference
        self.reference = self.toward(self.joint_goal(action))
        gap = float(np.clip(action[-1], 0.0, 1.0)) * config.GRIPPER_OPEN_WIDTH
        return before, self.reference, gap


class EndEffectorActions(JointActions):
    """``ee_delta`` mode (see the module docstring)."""

    def reset(self, arm_q: np.ndarray, arm_error: np.ndarray) -> None:
        super().reset(arm_q, arm_error)
        #: The last IK solution (the joint goal the reference moves towards) and its target.
        self.solution = self.reference.copy()
        pose = tcp_pose(self.ik, self.reference, self.arm_error)
        self.target, self.yaw = pose[:3], float(pose[3])
        #: Whether the last action's target was refused (out of the hand's reach).
        self.refused = False

    def joint_goal(self, action: np.ndarray) -> np.ndarray:
        pose = tcp_pose(self.ik, self.measured, self.arm_error)
        target = np.clip(self.target + action[:3], pose[:3] - MAX_STEP, pose[:3] + MAX_STEP)
        target = np.clip(target, *WORKSPACE)
        yaw = float(np.clip(self.yaw + action[3], pose[3] - MAX_YAW_STEP, pose[3] + MAX_YAW_STEP))
        for seed, posture in ((self.solution, self.solution), (self.solution, None),
                              (None, None)):
            try:
                q = self.ik.solve(target + self.arm_error, yaw, seed=seed, posture=posture)
            except UnreachablePoseError:
                continue
            self.refused = False
            self.solution, self.target, self.yaw = q, target, yaw
            return q
        self.refused = True
        return self.solution
