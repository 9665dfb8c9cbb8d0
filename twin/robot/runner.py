"""The robot's motion in physics: transits, Cartesian lines and gripper actions of planned chains.

:class:`MotionRunner` owns a prepared scene (:func:`twin.robot.sim_setup.prepare_scene`), its
:class:`~twin.robot.executor.Executor`, the planner and the collision checker. It executes a
:class:`~twin.robot.arm_planner.PlannedChain` item by item: a joint-space transit (ruckig) to the
chain's first configuration, each line as a path trajectory (ruckig along the IK samples), each
grip as a force-limited close (checked with :mod:`twin.robot.grasp_check`) or an open, each
reconfiguration as a joint-space move. The arm stops at every waypoint until it is within
:data:`~twin.core.motion_config.SETTLE_TOLERANCE` of it (at least
:data:`~twin.core.motion_config.WAYPOINT_SETTLE`). Before it runs, every
trajectory is checked for collisions kinematically (:mod:`twin.robot.collision_check`); what the
check finds is recorded, not avoided.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from twin import config
from twin.robot.arm_planner import ArmPlanner, PlannedChain, PlannedLine, Reconfigure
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

    # ----------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated time (s)."""
        return self.executor.time

    def _run(self, traj: Trajectory, label: str, *, holding: str | None, ignore: tuple[str, ...],
             collisions: list[Collision]) -> None:
        opening = self.executor.finger_opening()
        collisions += self.checker.check(label, traj.q, opening, held_piece=holding,
                                         ignore_pieces=ignore, stride=COLLISION_STRIDE)
        self.executor.run(traj)
        self.executor.settle(traj.q[-1])

    def transit(self, q_goal: np.ndarray, label: str = "transit",
                collisions: list[Collision] | None = None) -> None:
        """Move the arm in joint space to a configuration (gripper as it is)."""
        traj = joint_move(self.executor.arm_q(), q_goal, self.limits, self.executor.dt)
        self._run(traj, label, holding=None, ignore=(),
                  collisions=collisions if collisions is not None else [])

    def go_home(self, collisions: list[Collision] | None = None) -> None:
        """Open the gripper if needed and return to the start pose (the ``ready`` view)."""
        if self.executor.finger_opening() < self.open_gap / 2 - 1e-3:
            self.executor.move_gripper(self.open_gap)
        self.transit(self.home, "home", collisions)

    # ----------------------------------------------------------------------------------------
    def run_chain(self, planned: PlannedChain) -> ChainResult:
        """Execute a planned chain: transit to its start, then its lines and grips.

        Raises:
            GraspFailedError: If the close does not get the piece or the piece is lost on the
                way (the gripper is left as it is, the arm where it stopped).
            twin.robot.executor.PhysicsBlowUpError: If the simulation becomes unstable.
        """
        result = ChainResult()
        start = self.time
        name = planned.chain.piece_name
        piece_type = planned.chain.step.piece.piece_type
        self.transit(planned.q_start, "transit", result.collisions)
        holding: str | None = None
        for item in planned.items:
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
                    self.executor.move_gripper(self.open_gap)
                    holding = None
            elif isinstance(item, PlannedLine):
                traj = path_move(item.path, self.limits, self.executor.dt)
                ignore = (name,)
                self._run(traj, item.line.label, holding=holding, ignore=ignore,
                          collisions=result.collisions)
            elif isinstance(item, Reconfigure):
                traj = joint_move(item.q_from, item.q_to, self.limits, self.executor.dt)
                self._run(traj, "reconfigure", holding=holding, ignore=(name,),
                          collisions=result.collisions)
        result.duration = self.time - start
        return result

    def release_and_retreat(self) -> None:
        """After a failure: open the gripper and go home (best effort, for the report)."""
        self.executor.move_gripper(self.open_gap)
        self.go_home()
