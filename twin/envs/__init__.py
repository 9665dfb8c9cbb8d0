"""The grasp and the move as ``dm_env`` environments (dm-control's interface), and a Gymnasium
wrapper (:mod:`twin.envs.gym`, the optional extra ``rl``). See ``docs/envs.md``.

``twin.envs.make("grasp", seed=S)`` returns a :class:`dm_env.Environment`; so does ``"move"``.
"""

from twin.envs.registry import TASKS, make

__all__ = ["TASKS", "make"]
