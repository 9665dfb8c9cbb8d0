"""The robot's motion in physics: transits, Cartesian lines and gripper actions of planned chains.

:class:`MotionRunner` owns a prepared scene (:func:`twin.robot.sim_setup.prepare_scene`), its
:class:`~twin.robot.executor.Executor`, the planner and the collision checker. It executes a
:class:`~twin.robot.arm_planner.PlannedChain` item by item: a joint-space transit (ruckig) to the
chain's first configuration, each line as a path trajectory (ruckig along the IK samples), each
grip as a force-limited close (checked with :mod:`twin.robot.grasp_check`) or an open, each
reconfiguration as a joint-space move. Given the chain or configuration that comes next
(``then``), the transits flow into a chain's first line and out of its last one without
stopping (:mod:`twin.robot.blending`); everywhere else the arm stops at the waypoint until it is
within :data:`~twin.core.motion_config.SETTLE_TOLERANCE` of it (at least
:data:`~twin.core.motion_config.WAYPOINT_SETTLE`). Before it runs, every
trajectory is checked for collisions kinematically (:mod:`twin.robot.collision_check`); what the
check finds is recorded, not avoided.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from twin import config
from twin.core import motion_config
from twin.kinematics.hand import ARM_DOF
from twin.robot.arm_planner import ArmPlanner, PlannedChain, PlannedLine, Reconfigure
from twin.robot.blending import Junction, entry_line, exit_line, junction
from twin.robot.collision_check import Collision, CollisionChecker
from twin.robot.errors import GraspFailedError
from twin.robot.executor import Executor
from twin.robot.grasp_check import GraspOutcome, assess_grasp, still_held
from twin.robot.sim_setup import prepare_scene
from twin.robot.trajectory import JointLimits, Trajectory, joint_move, path_move
from twin.robot.waypoints import Grip
from twin.scenes.builder import TwinScene

#: Check every n-th sample of a trajectory for collisions (10 ms at the 2 ms timestep).
COLLISION_STRIDE = 5


@dataclass
class ChainResult:
    """What executing one chain did.

    Attributes:
        duration: Simulated time it took, transit included (s).
        grasp: The grasp's outcome (None if it never closed).
        collisions: Collisions the kinematic check found on its trajectories.
    """

    duration: float = 0.0
    grasp: GraspOutcome | None = None
    collisions: list[Collision] = field(default_factory=list)


class MotionRunner:
    """Executes planned motion on a scene's robot (see the module docstring).

    Args:
        scene: A scene from :func:`twin.scenes.builder.build_scene`; it is prepared (copied and
            recompiled) unless ``prepared`` says it already is.
        speed: Speed scale of the joint limits (the real robot: :data:`twin.config.SPEED_SCALE`).
        on_frame: Called with the executor at the video frame rate.
        fps: Video frame rate.
        prepared: Whether ``scene`` comes from :func:`prepare_scene` already.
        planner: A planner to share between runners (its IK model is robot-only).
    """

    def __init__(self, scene: TwinScene, *, speed: float = 1.0,
                 on_frame: Callable[[Executor], None] | None = None, fps: float = 25.0,
                 prepared: bool = False, planner: ArmPlanner | None = None) -> None:
        self.scene = scene if prepared else prepare_scene(scene)
        self.executor = Executor(self.scene, on_frame=on_frame, fps=fps)
        self.limits = JointLimits.panda(speed)
        self.speed = speed
        self.planner = planner or ArmPlanner(board_yaw=self.scene.config.board_pose.yaw)
        self.checker = CollisionChecker(self.scene, self.executor.arm_qpos,
                                        self.executor.finger_qpos)
        self.home = self.executor.arm_q()
        self.open_gap = config.GRIPPER_OPEN_WIDTH
        #: The simulated arm's absolute positioning error: a world (3,) offset (m) the physical
        #: arm adds to every commanded TCP target (zero: it goes exactly where commanded). It is
        #: part of the truth, not of the robot's belief.
        self.arm_error = np.zeros(3)
        #: The arm's reference (q, qd, qdd) where the last trajectory left it moving (None: at
        #: rest, after a settle).
        self._moving: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        #: The junction decided when the last chain was left moving: (what it leads to, it).
        self._pending: tuple[PlannedChain | np.ndarray, Junction] | None = None
        model = self.planner.ik.model
        self.bounds = (model.jnt_range[:ARM_DOF, 0].copy(), model.jnt_range[:ARM_DOF, 1].copy())

    # ----------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self.executor.time

    def _run(self, traj: Trajectory, label: str, *, holding: str | None, ignore: tuple[str, ...],
             collisions: list[Collision]) -> None:
        """Check and execute a trajectory; settle at its end if it ends at rest."""
        opening = self.executor.finger_opening()
        collisions += self.checker.check(label, traj.q, opening, held_piece=holding,
                                         ignore_pieces=ignore, stride=COLLISION_STRIDE)
        self.executor.run(traj)
        if np.any(traj.qd[-1]) or np.any(traj.qdd[-1]):
            self._moving = (traj.q[-1].copy(), traj.qd[-1].copy(), traj.qdd[-1].copy())
        else:
            self._moving = None
            self.executor.settle(traj.q[-1])

    def _stop_moving(self) -> None:
        """Bring a moving arm to rest where its reference goes (after an interrupted chain)."""
        if self._moving is None:
            return
        q, qd, qdd = self._moving
        self._pending = None
        self._run(joint_move(q, q, self.limits, self.executor.dt, v0=qd, a0=qdd), "stop",
                  holding=None, ignore=(), collisions=[])

    def junction_to(self, after: PlannedChain | np.ndarray) -> Junction:
        """Return the transit from the arm's configuration at rest to a chain or configuration."""
        return junction(self.executor.arm_q(), after, self.limits, self.executor.dt, self.bounds)

    def transit(self, q_goal: np.ndarray, label: str = "transit",
                collisions: list[Collision] | None = None) -> None:
        """Move the arm in joint space to a configuration (gripper as it is), stopping there."""
        collisions = collisions if collisions is not None else []
        pending = self._pending
        if pending is not None and pending[0] is q_goal:
            traj = pending[1].transit
        else:
            self._stop_moving()
            traj = joint_move(self.executor.arm_q(), q_goal, self.limits, self.executor.dt)
        self._pending = None
        self._run(traj, label, holding=None, ignore=(), collisions=collisions)

    def go_home(self, collisions: list[Collision] | None = None) -> None:
        """Open the gripper if needed and return to the start pose (the ``ready`` view)."""
        if self.executor.finger_opening() < self.open_gap / 2 - 1e-3:
            self._stop_moving()
            self.executor.move_gripper(self.open_gap)
        self.transit(self.home, "home", collisions)

    # ----------------------------------------------------------------------------------------
    def _entry(self, planned: PlannedChain) -> tuple[Trajectory, float]:
        """Return the transit into a chain and the speed its first line is entered at."""
        pending = self._pending
        self._pending = None
        if pending is not None and pending[0] is planned:
            return pending[1].transit, pending[1].entry_speed
        self._stop_moving()
        j = self.junction_to(planned)
        return j.transit, j.entry_speed

    def _line_trajectory(self, item: PlannedLine, start_speed: float,
                         end_speed: float) -> Trajectory:
        return path_move(item.path, self.limits, self.executor.dt, start_speed=start_speed,
                         end_speed=end_speed)

    def run_chain(self, planned: PlannedChain,
                  then: PlannedChain | np.ndarray | None = None) -> ChainResult:
        """Execute a planned chain: transit to its start, then its lines and grips.

        Args:
            planned: The chain.
            then: What comes after it: the next chain, or a configuration (the start pose,
                :attr:`home`) the next :meth:`transit` goes to. Given, the chain's last line
                flows into that transit (:mod:`twin.robot.blending`); None: it ends at rest.

        Raises:
            GraspFailedError: If the close does not get the piece or the piece is lost on the
                way (the gripper is left as it is, the arm where it stopped).
            twin.robot.executor.PhysicsBlowUpError: If the simulation becomes unstable.
        """
        result = ChainResult()
        start = self.time
        name = planned.chain.piece_name
        piece_type = planned.chain.step.piece.piece_type
        transit, entry_speed = self._entry(planned)
        first, last = entry_line(planned), exit_line(planned)
        if first is not None and entry_speed > 0.0:
            try:
                first_traj = self._line_trajectory(first, entry_speed, 0.0)
            except RuntimeError:  # the line cannot take that speed: stop before it after all
                entry_speed = 0.0
                transit = joint_move(transit.q[0], planned.q_start, self.limits,
                                     self.executor.dt, v0=transit.qd[0], a0=transit.qdd[0])
        self._run(transit, "transit", holding=None, ignore=(), collisions=result.collisions)
        holding: str | None = None
        for index, item in enumerate(planned.items):
            if isinstance(item, Grip):
                if item.action == "close":
                    state = self.executor.move_gripper(0.0)
                    outcome = assess_grasp(self.scene.model, self.scene.data, name, piece_type,
                                           state.opening)
                    result.grasp = outcome
                    if not outcome.success:
                        result.duration = self.time - start
                        raise GraspFailedError(outcome)
                    holding = name
                else:
                    if holding and not still_held(self.scene.model, self.scene.data, name,
                                                  piece_type):
                        raise GraspFailedError(GraspOutcome(
                            name, False, self.executor.finger_opening(), 0.0, 0.0, False, False,
                            "the piece slipped out of the fingers on the way"))
                    # A piece set down: the lift goes straight up once the fingers are clear of
                    # it. A piece dropped (into the capture box) falls between the fingers: they
                    # open fully before the arm moves on.
                    set_down = index + 1 < len(planned.items)
                    clear = self.executor.finger_opening() + motion_config.RELEASE_CLEARANCE
                    self.executor.move_gripper(
                        self.open_gap, until=min(clear, self.open_gap / 2) if set_down else None)
                    holding = None
            elif isinstance(item, PlannedLine):
                if item is first and entry_speed > 0.0:
                    traj = first_traj
                elif item is last and then is not None:
                    traj = self._leave(planned, item, then)
                else:
                    traj = self._line_trajectory(item, 0.0, 0.0)
                ignore = (name,)
                self._run(traj, item.line.label, holding=holding, ignore=ignore,
                          collisions=result.collisions)
            elif isinstance(item, Reconfigure):
                traj = joint_move(item.q_from, item.q_to, self.limits, self.executor.dt)
                self._run(traj, "reconfigure", holding=holding, ignore=(name,),
                          collisions=result.collisions)
        if then is not None and self._pending is None:  # it ends at rest: plan on from there
            self._pending = (then, junction(planned, then, self.limits, self.executor.dt,
                                            self.bounds))
        result.duration = self.time - start
        return result

    def _leave(self, planned: PlannedChain, item: PlannedLine,
               then: PlannedChain | np.ndarray) -> Trajectory:
        """Return the chain's last line's trajectory, flowing into the transit to ``then``."""
        j = junction(planned, then, self.limits, self.executor.dt, self.bounds)
        if j.exit_speed > 0.0:
            try:
                traj = self._line_trajectory(item, 0.0, j.exit_speed)
            except RuntimeError:  # the line cannot take that speed: stop at its end
                j = junction(planned, then, self.limits, self.executor.dt, self.bounds,
                             exit_speed=0.0)
                traj = self._line_trajectory(item, 0.0, 0.0)
        else:
            traj = self._line_trajectory(item, 0.0, 0.0)
        self._pending = (then, j)
        return traj

    def release_and_retreat(self) -> None:
        """After a failure: open the gripper and go home (best effort, for the report)."""
        self._stop_moving()
        self.executor.move_gripper(self.open_gap)
        self.go_home()
