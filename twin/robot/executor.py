"""Runs trajectories on the simulated robot: position actuators, physics steps, health checks.

The :class:`Executor` steps MuJoCo and, before every step, sets the arm's position actuators to
the trajectory's sample at that time. The Menagerie servos are PD controllers,
``force = kp (ctrl - q) - kd qdot``; commanding
``ctrl = q_ref + (kd / kp) qdot_ref + M(q) qddot_ref / kp`` turns the damping into tracking of
the reference velocity and feeds the inertial torque of the reference acceleration forward, both
through the servos (within their force limits), so the arm follows a moving reference without
the lag of ``kd / kp`` = 0.1 s (gravity is compensated, see :mod:`twin.robot.sim_setup`). The
gripper actuator holds its last command.

Every few steps the executor checks the simulation's health and raises
:class:`PhysicsBlowUpError` on a non-finite state, a MuJoCo instability warning or a piece flying
off (faster than :data:`~twin.core.motion_config.FLYING_SPEED` or outside the table's space).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from twin.assets import gripper as gripper_asset
from twin.assets import robot
from twin.core import motion_config
from twin.robot.errors import PhysicsBlowUpError
from twin.robot.sim_setup import gripper_actuator_name
from twin.robot.trajectory import Trajectory
from twin.scenes.builder import PANDA_PREFIX, TwinScene

#: Steps between two health checks.
HEALTH_INTERVAL = 10
#: Space the pieces must stay in (world, m): |x|, |y - 0.35| and z bounds.
_SPACE = (1.0, 1.0, -0.2, 1.5)


@dataclass(frozen=True)
class GripperState:
    """The fingers after a gripper command.

    Attributes:
        opening: Mean finger joint position (m): half the gap between the inner faces.
        settled: Whether the fingers stopped before the timeout.
        duration: Time the command took (s).
    """

    opening: float
    settled: bool
    duration: float


class Executor:
    """Steps a prepared scene and drives its robot (see the module docstring).

    Args:
        scene: A scene from :func:`twin.robot.sim_setup.prepare_scene`.
        on_frame: Called with the executor every ``1 / fps`` s of simulated time (video).
        fps: Frame rate of ``on_frame``.
    """

    def __init__(self, scene: TwinScene, *, on_frame: Callable[["Executor"], None] | None = None,
                 fps: float = 25.0) -> None:
        self.scene = scene
        self.model = scene.model
        self.data = scene.data
        self.dt = float(self.model.opt.timestep)
        m = self.model
        joints = [m.joint(PANDA_PREFIX + j) for j in robot.ARM_JOINTS]
        self.arm_qpos = np.array([m.jnt_qposadr[j.id] for j in joints])
        self.arm_dof = np.array([m.jnt_dofadr[j.id] for j in joints])
        self.arm_act = np.array([m.actuator(PANDA_PREFIX + j.replace("joint", "actuator")).id
                                 for j in robot.ARM_JOINTS])
        self.ff_gain = np.array([m.actuator_biasprm[a, 2] / m.actuator_biasprm[a, 1]
                                 for a in self.arm_act])
        self.kp = m.actuator_gainprm[self.arm_act, 0].copy()
        self._acc = np.zeros(m.nv)
        self._torque = np.zeros(m.nv)
        self.ctrl_lo = m.actuator_ctrlrange[self.arm_act, 0]
        self.ctrl_hi = m.actuator_ctrlrange[self.arm_act, 1]
        self.gripper_act = m.actuator(gripper_actuator_name()).id
        fingers = [m.joint(PANDA_PREFIX + f) for f in ("finger_joint1", "finger_joint2")]
        self.finger_qpos = np.array([m.jnt_qposadr[f.id] for f in fingers])
        self.finger_dof = np.array([m.jnt_dofadr[f.id] for f in fingers])
        self.piece_qpos = []
        self.piece_dof = []
        for place in scene.placements:
            joint = m.body(scene.piece_body(place.name)).jntadr[0]
            self.piece_qpos.append(m.jnt_qposadr[joint])
            self.piece_dof.append(m.jnt_dofadr[joint])
        self.piece_qpos = np.array(self.piece_qpos, dtype=int)
        self.piece_dof = np.array(self.piece_dof, dtype=int)
        self.on_frame = on_frame
        self.frame_period = 1.0 / fps
        self._next_frame = self.data.time
        self._steps = 0

    def set_frame_callback(self, on_frame: Callable[["Executor"], None] | None,
                           fps: float = 25.0) -> None:
        """Call ``on_frame`` every ``1 / fps`` s of simulated time from now on (None: stop)."""
        self.on_frame = on_frame
        self.frame_period = 1.0 / fps
        self._next_frame = self.data.time

    # ----------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return float(self.data.time)

    def arm_q(self) -> np.ndarray:
        """Return the arm's 7 joint angles."""
        return self.data.qpos[self.arm_qpos].copy()

    def finger_opening(self) -> float:
        """Return the mean finger joint position (m)."""
        return float(self.data.qpos[self.finger_qpos].mean())

    def set_gripper_gap(self, gap: float) -> None:
        """Command the gripper to a gap between the fingers (m); 0 closes with the force limit."""
        self.data.ctrl[self.gripper_act] = gripper_asset.ctrl_for_gap(gap)

    # ----------------------------------------------------------------------------------------
    def step(self, q_ref: np.ndarray | None = None, qd_ref: np.ndarray | None = None,
             qdd_ref: np.ndarray | None = None) -> None:
        """Advance one physics step, with the arm tracking a reference (or holding its command).

        Args:
            q_ref: Reference joint angles (None: keep the last command).
            qd_ref: Reference joint velocities (velocity feed-forward through the damping).
            qdd_ref: Reference joint accelerations: the inertial torque ``M(q) qdd_ref`` is fed
                forward through the servos too (as ``torque / kp`` added to the command).
        """
        if q_ref is not None:
            ctrl = q_ref if qd_ref is None else q_ref + self.ff_gain * qd_ref
            if qdd_ref is not None:
                self._acc[:] = 0.0
                self._acc[self.arm_dof] = qdd_ref
                mujoco.mj_mulM(self.model, self.data, self._torque, self._acc)
                ctrl = ctrl + self._torque[self.arm_dof] / self.kp
            self.data.ctrl[self.arm_act] = np.clip(ctrl, self.ctrl_lo, self.ctrl_hi)
        mujoco.mj_step(self.model, self.data)
        self._steps += 1
        if self._steps % HEALTH_INTERVAL == 0:
            self.check_health()
        if self.on_frame is not None and self.data.time >= self._next_frame - 1e-9:
            self._next_frame += self.frame_period
            self.on_frame(self)

    def run(self, traj: Trajectory) -> None:
        """Execute a trajectory sampled at the physics timestep."""
        if abs(traj.dt - self.dt) > 1e-12:
            raise ValueError(f"trajectory sampled every {traj.dt} s, physics steps {self.dt} s")
        for k in range(1, len(traj.q)):
            self.step(traj.q[k], traj.qd[k], traj.qdd[k])

    def settle(self, q_goal: np.ndarray, minimum: float = motion_config.WAYPOINT_SETTLE,
               tolerance: float = motion_config.SETTLE_TOLERANCE,
               timeout: float = motion_config.SETTLE_TIMEOUT,
               speed: float = motion_config.SETTLE_SPEED) -> float:
        """Hold the arm's command until it is within ``tolerance`` (rad) of ``q_goal``, at rest.

        At rest: every arm joint slower than ``speed`` (rad/s). Holds at least ``minimum`` and
        at most ``timeout`` seconds; returns the time held.
        """
        start = self.time
        while self.time - start < timeout:
            if (self.time - start >= minimum - 1e-12
                    and float(np.abs(self.arm_q() - q_goal).max()) < tolerance
                    and float(np.abs(self.data.qvel[self.arm_dof]).max()) < speed):
                break
            self.step()
        return self.time - start

    def hold(self, duration: float) -> None:
        """Keep the current commands for a duration (s)."""
        for _ in range(int(round(duration / self.dt))):
            self.step()

    def move_gripper(self, gap: float, timeout: float = motion_config.GRIPPER_TIMEOUT,
                     until: float | None = None) -> GripperState:
        """Command a gap and step until the fingers stop (or the timeout), arm held.

        Args:
            gap: The gap (m); 0 closes with the force limit.
            timeout: Longest wait (s).
            until: Stop waiting as soon as the fingers are open this far (mean finger joint
                position, m), still opening (a release: the fingers are clear of the piece).

        Returns:
            Where the fingers stopped (or stood when ``until`` was reached; ``settled`` then).
        """
        self.set_gripper_gap(gap)
        start = self.time
        still = 0.0
        min_time = 0.03
        while self.time - start < timeout:
            self.step()
            if until is not None and self.finger_opening() >= until:
                return GripperState(self.finger_opening(), True, self.time - start)
            speed = float(np.abs(self.data.qvel[self.finger_dof]).max())
            still = still + self.dt if speed < motion_config.GRIPPER_SETTLE_SPEED else 0.0
            if still >= 0.02 and self.time - start >= min_time:
                return GripperState(self.finger_opening(), True, self.time - start)
        return GripperState(self.finger_opening(), False, self.time - start)

    # ----------------------------------------------------------------------------------------
    def check_health(self) -> None:
        """Raise :class:`PhysicsBlowUpError` if the simulation is no longer sound."""
        d = self.data
        if not (np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()):
            raise PhysicsBlowUpError(f"non-finite simulation state at t = {d.time:.3f} s")
        if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
            raise PhysicsBlowUpError(f"MuJoCo reported unstable accelerations at t = {d.time:.3f} s")
        if len(self.piece_dof):
            lin = np.stack([d.qvel[self.piece_dof + k] for k in range(3)], axis=1)
            speed = np.linalg.norm(lin, axis=1)
            pos = np.stack([d.qpos[self.piece_qpos + k] for k in range(3)], axis=1)
            fast = int(np.argmax(speed))
            if speed[fast] > motion_config.FLYING_SPEED:
                name = self.scene.placements[fast].name
                raise PhysicsBlowUpError(
                    f"piece {name} flies at {speed[fast]:.1f} m/s at t = {d.time:.3f} s")
            out = ((np.abs(pos[:, 0]) > _SPACE[0]) | (np.abs(pos[:, 1] - 0.35) > _SPACE[1])
                   | (pos[:, 2] < _SPACE[2]) | (pos[:, 2] > _SPACE[3]))
            if out.any():
                name = self.scene.placements[int(np.argmax(out))].name
                raise PhysicsBlowUpError(f"piece {name} left the table's space at t = {d.time:.3f} s")


