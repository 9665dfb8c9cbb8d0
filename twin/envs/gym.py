"""The same tasks as Gymnasium environments (the optional extra ``rl``: ``pip install .[rl]``).

:class:`GymEnv` wraps a :func:`twin.envs.make` environment: its spaces come from the dm_env specs
(:func:`space`: a ``BoundedArray`` becomes a ``Box`` with its bounds, an ``Array`` an unbounded
``Box``, the observation dict a ``Dict``), ``reset(seed=S)`` restarts the task's episodes of seed
S (so the same seed gives the same episode, as Gymnasium asks), a ``LAST`` step with discount 0
is ``terminated`` and one with discount 1 (the step limit) ``truncated``. ``render()``
(``render_mode="rgb_array"``) draws the scene's overview camera.

Gymnasium is imported here only; ``import twin.envs`` does not need it. Importing this module
registers ``ChessTwin/Grasp-v0`` and ``ChessTwin/Move-v0`` for ``gymnasium.make``.
"""

from __future__ import annotations

import gymnasium
import numpy as np
from dm_env import specs
from gymnasium import spaces

from twin.envs.registry import make

#: Size (height, width) of :meth:`GymEnv.render`'s image.
RENDER_SIZE = (240, 320)


def space(spec) -> spaces.Space:
    """Return the Gymnasium space of a dm_env spec (an array spec or a dict of them)."""
    if isinstance(spec, dict):
        return spaces.Dict({name: space(s) for name, s in spec.items()})
    if isinstance(spec, specs.BoundedArray):
        low = np.broadcast_to(spec.minimum, spec.shape).astype(spec.dtype)
        high = np.broadcast_to(spec.maximum, spec.shape).astype(spec.dtype)
        return spaces.Box(low, high, spec.shape, spec.dtype)
    return spaces.Box(-np.inf, np.inf, spec.shape, spec.dtype)


class GymEnv(gymnasium.Env):
    """A chess-twin task as a ``gymnasium.Env`` (see the module docstring).

    Args:
        name: ``grasp`` or ``move``.
        seed: Seed of the episodes until ``reset(seed=...)`` gives another.
        render_mode: None or ``rgb_array``.
        **options: The task's options (:func:`twin.envs.make`).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, name: str = "grasp", seed: int | None = None,
                 render_mode: str | None = None, **options) -> None:
        self.env = make(name, seed=seed, **options)
        self.observation_space = space(dict(self.env.observation_spec()))
        self.action_space = space(self.env.action_spec())
        self.render_mode = render_mode
        self.metadata = {**self.metadata,
                         "render_fps": round(1.0 / self.env.control_timestep())}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.env.task.reseed(seed)
        step = self.env.reset()
        return dict(step.observation), {}

    def step(self, action):
        step = self.env.step(np.asarray(action, dtype=np.float64))
        last = step.last()
        terminated = bool(last and step.discount == 0.0)
        truncated = bool(last and not terminated)
        return dict(step.observation), float(step.reward), terminated, truncated, {}

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        height, width = RENDER_SIZE
        return self.env.task.rig.renderer.render("overview", width, height)

    def close(self) -> None:
        self.env.close()


def make_gym(name: str = "grasp", **kwargs) -> GymEnv:
    """Return a task as a Gymnasium environment (the entry point of the registered ids)."""
    return GymEnv(name, **kwargs)


for _id, _name in (("ChessTwin/Grasp-v0", "grasp"), ("ChessTwin/Move-v0", "move")):
    if _id not in gymnasium.registry:
        gymnasium.register(_id, entry_point="twin.envs.gym:make_gym", kwargs={"name": _name})
