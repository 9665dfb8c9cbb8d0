"""What the grasp and the move share: a ``dm_control.rl.control.Task`` over the project's scene.

One episode:

1. :meth:`ChessTask.initialize_episode`: the scene as built (arm at the start pose, gripper
   open), the task's randomization (:meth:`ChessTask.arrange`), one
   draw of the error model and the robot's belief: its hover localization through the drawn
   errors (:func:`twin.closedloop.belief.localized_world`) or, with ``belief="truth"``, the
   oracle (:meth:`twin.robot.world_model.WorldModel.oracle`);
   (the task's piece turned by a random yaw);
2. each action: the action mode moves the arm's reference and commands the gripper
   (:mod:`twin.envs.actions`), the physics takes ``500 / control_hz`` steps
   (:class:`twin.envs.physics.TwinPhysics`), the truth is scored (:mod:`twin.envs.scoring`).

Rewards: :data:`SUCCESS_REWARD` on the action that succeeds (the task's :meth:`succeeded`),
less :data:`DISTURB_PENALTY` for each other piece that this action moved beyond the tolerance.
The episode ends (termination, discount 0) on success, on a piece knocked over or a physics
blow-up (:data:`FAIL_REWARD`), and is truncated (discount 1) after the step limit by
dm-control's control loop.

Every random number of an episode comes from ``np.random.default_rng([seed, episode])``: the same
seed gives the same episodes, whatever ran before in the process.
"""

from __future__ import annotations

import abc
import math

import mujoco
import numpy as np
from dm_control.rl import control

from twin import config
from twin.closedloop.belief import localized_world
from twin.core.transforms import quat_z
from twin.envs.actions import EndEffectorActions, JointActions
from twin.envs.observations import observe
from twin.envs.options import EnvOptions
from twin.envs.rig import Rig
from twin.envs.scoring import Scoring
from twin.envs.spec import action_spec, observation_spec
from twin.robot.world_model import WorldModel
from twin.scenes.render import extrinsics

#: Reward of the action that completes the task.
SUCCESS_REWARD = 1.0
#: Reward of an action that knocks a piece over or blows the physics up (the episode ends).
FAIL_REWARD = -1.0
#: Penalty for each piece other than the task's that an action moves beyond the tolerance.
DISTURB_PENALTY = 0.2


class ChessTask(control.Task):
    """A task on the table scene (see the module docstring); subclasses say what succeeds.

    Args:
        rig: The scene and its machinery.
        options: The checked common options.
        piece: Placement name of the piece the task is about.
        seed: The seed of the episodes (None: fresh entropy, drawn once).
    """

    #: The task's name and its default step limit (actions per episode).
    name = ""
    default_step_limit = 100

    def __init__(self, rig: Rig, options: EnvOptions, piece: str, seed: int | None) -> None:
        self.rig = rig
        self.options = options
        self.piece = piece
        self.scoring = Scoring(rig.scene, piece)
        ex = rig.executor
        mode = EndEffectorActions if options.action == "ee_delta" else JointActions
        self.actions = mode(rig.ik, options.substeps * ex.dt, ex.ctrl_lo, ex.ctrl_hi)
        self._action_spec = action_spec(options.action, ex.ctrl_lo, ex.ctrl_hi)
        self._observation_spec = observation_spec(options)
        self.R_hover = (rig.capture.T_world_cam[:3, :3] if rig.capture is not None
                        else extrinsics(rig.scene, "hover")[:3, :3])
        self.world = WorldModel.oracle(rig.scene)
        self.arm_error = np.zeros(3)
        self._outcome: tuple[float, float | None] = (0.0, None)
        model = rig.scene.model
        self._piece_adr = int(model.jnt_qposadr[model.body(rig.scene.piece_body(piece)).jntadr[0]])
        self._facing = next(p.yaw for p in rig.scene.placements if p.name == piece)
        self.reseed(seed)

    @property
    def step_limit(self) -> int:
        """Actions per episode before it is truncated."""
        return self.options.step_limit or self.default_step_limit

    def reseed(self, seed: int | None) -> None:
        """Start the sequence of episodes of a seed afresh (None: fresh entropy)."""
        self.seed = int(np.random.SeedSequence().entropy) if seed is None else int(seed)
        self.episode = 0

    # -- dm_control.rl.control.Task -----------------------------------------------------------
    def initialize_episode(self, physics) -> None:
        rng = np.random.default_rng([self.seed, self.episode])
        self.episode += 1
        scene, data = self.rig.scene, self.rig.scene.data
        data.qpos[:], data.ctrl[:] = self.rig.initial
        data.qvel[:] = 0.0
        self.arrange(rng)
        mujoco.mj_forward(scene.model, data)
        draw = self.options.model().draw(rng, self.R_hover)
        if self.options.belief == "localized":
            self.world, _ = localized_world(scene, self.rig.capture, draw, rng)
        else:
            self.world = WorldModel.oracle(scene)
        self.arm_error = np.asarray(draw.arm_board, dtype=float)
        self.actions.reset(self.rig.executor.arm_q(), self.arm_error)
        self.scoring.begin()
        self._outcome = (0.0, None)

    def before_step(self, action, physics) -> None:
        before, after, gap = self.actions.apply(action, self.rig.executor.arm_q())
        physics.segment = (before, after)
        self.rig.executor.set_gripper_gap(gap)

    def after_step(self, physics) -> None:
        self._outcome = self.evaluate(physics.failure)

    def get_reward(self, physics) -> float:
        return self._outcome[0]

    def get_termination(self, physics) -> float | None:
        return self._outcome[1]

    def get_observation(self, physics):
        return observe(self.rig, self.options, self.arm_error, self.world.board_pose)

    def observation_spec(self, physics):
        return self._observation_spec

    def action_spec(self, physics):
        return self._action_spec

    # -- the task's own ----------------------------------------------------------------------
    def arrange(self, rng: np.random.Generator) -> None:
        """Randomize an episode's scene (its data set back as built): the task's piece is
        turned by a random yaw about its axis, as in the grasp benchmark's trials."""
        yaw = self._facing + float(rng.uniform(-math.pi, math.pi))
        self.rig.scene.data.qpos[self._piece_adr + 3:self._piece_adr + 7] = quat_z(yaw)

    @abc.abstractmethod
    def succeeded(self) -> bool:
        """Whether the task is done (from the truth): each task says (the grasp, the move)."""

    def evaluate(self, failure: str = "") -> tuple[float, float | None]:
        """Return (reward, discount or None) of the state after an action.

        Args:
            failure: Why the physics stopped (a blow-up), or "".
        """
        if failure or self.scoring.knocked_over():
            return FAIL_REWARD, 0.0
        disturbed = len(self.scoring.newly_disturbed())
        reward = -DISTURB_PENALTY * disturbed if disturbed else 0.0
        if self.succeeded():
            return reward + SUCCESS_REWARD, 0.0
        return reward, None

    def close(self) -> None:
        """Free the renderer."""
        self.rig.close()


def board_pose_of(values: np.ndarray) -> config.BoardPose:
    """Return a ``believed_board_pose`` observation as a board pose."""
    x, y, z, yaw = (float(v) for v in values)
    return config.BoardPose(x=x, y=y, yaw=yaw, z=z)
