"""dm-control's ``Physics`` over the project's scene, stepped by the project's executor.

:class:`dm_control.rl.control.Environment` (the control loop of dm-control's suite: reset,
action repeats, step limit, truncation with discount 1) needs a ``Physics``. dm-control's MuJoCo
``Physics`` wraps an existing ``mujoco.MjData`` without a copy, so :class:`TwinPhysics` *is* the
scene's data: the renderer, the executor, the scoring and dm-control's named indexing
(``physics.named.data.qpos[...]``) all see one state.

Only its stepping is the project's: each physics step goes through
:meth:`twin.robot.executor.Executor.step`, with the arm tracking the reference an action set
(:attr:`TwinPhysics.segment`: from one joint reference to the next over the action's physics
steps, the velocity fed forward through the servos' damping) and the executor's health checks.
A blow-up (a non-finite state, MuJoCo's instability warning, a piece flying off) does not raise
out of the control loop as dm-control's own check would: it is recorded
(:attr:`TwinPhysics.failure`), the physics stops advancing and the task ends the episode.
"""

from __future__ import annotations

import numpy as np
from dm_control import mujoco as dm_mujoco
from dm_control.mujoco import wrapper

from twin.robot.errors import PhysicsBlowUpError
from twin.robot.executor import Executor


class TwinPhysics(dm_mujoco.Physics):
    """The scene's data as a dm-control ``Physics`` (see the module docstring).

    Build it with :meth:`over`.
    """

    executor: Executor
    #: (q_from, q_to): the arm's joint reference at the start and end of the current action.
    segment: tuple[np.ndarray, np.ndarray] | None
    #: Why the physics stopped this episode (a blow-up), or "".
    failure: str

    @classmethod
    def over(cls, executor: Executor) -> "TwinPhysics":
        """Return the physics of an executor's scene, sharing its ``MjData``."""
        physics = cls(wrapper.MjData(executor.data))
        physics.executor = executor
        physics.segment = None
        physics.failure = ""
        return physics

    def reset(self, keyframe_id=None) -> None:
        """Reset the data (dm-control's reset) and forget the last episode's blow-up."""
        self.failure = ""
        self.segment = None
        super().reset(keyframe_id)

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps, the arm following :attr:`segment`."""
        if self.failure:
            return
        ex = self.executor
        q_ref = qd_ref = None
        if self.segment is not None:
            q_from, q_to = self.segment
            qd_ref = (q_to - q_from) / (nstep * ex.dt)
        try:
            for k in range(1, nstep + 1):
                if self.segment is not None:
                    q_ref = q_from + (q_to - q_from) * (k / nstep)
                ex.step(q_ref, qd_ref)
        except PhysicsBlowUpError as exc:
            self.failure = f"physics blow-up: {exc}"
