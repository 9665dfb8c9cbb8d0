"""``make(name, seed=..., **options)``: a task as a ``dm_env.Environment``.

The environment is dm-control's control loop (:class:`dm_control.rl.control.Environment`, the
loop of dm-control's suite and what acme's agents drive) over the task
(:class:`twin.envs.task.ChessTask`) and the scene's physics
(:class:`twin.envs.physics.TwinPhysics`): action repeats of ``500 / control_hz`` physics steps, a
``FIRST`` step from ``reset()`` (and from ``step()`` after a ``LAST``), truncation with
discount 1 after the step limit. Every option is checked before a scene is built; a bad one is
one :class:`~twin.envs.errors.EnvError` line.
"""

from __future__ import annotations

from dm_control.rl import control

from twin.envs import grasp, move
from twin.envs.errors import EnvError
from twin.envs.options import EnvOptions, check_options, option_names
from twin.envs.physics import TwinPhysics

#: Task name -> its module (``OPTIONS``: its own options and defaults; ``build``).
TASKS = {"grasp": grasp, "move": move}


class TwinEnvironment(control.Environment):
    """dm-control's control loop over a chess-twin task; :meth:`close` frees its renderer."""

    def close(self) -> None:
        self._task.close()


def make(name: str, seed: int | None = None, **options) -> TwinEnvironment:
    """Return a task as a ``dm_env.Environment``.

    Args:
        name: ``grasp`` or ``move`` (:data:`TASKS`).
        seed: Seed of the episodes: the same seed gives the same episodes (None: fresh entropy).
        **options: The common options (:class:`twin.envs.options.EnvOptions`: ``image_size``,
            ``images``, ``shadows``, ``action``, ``control_hz``, ``step_limit``, ``belief``,
            ``error_model``, ``start``, ``panda_path``) and the task's own (its ``OPTIONS``).

    Raises:
        EnvError: For an unknown task or option, or a value an option does not take.
    """
    if name not in TASKS:
        raise EnvError(f"unknown task {name!r}: choose one of {', '.join(TASKS)}")
    module = TASKS[name]
    common = set(option_names())
    unknown = sorted(set(options) - common - set(module.OPTIONS))
    if unknown:
        raise EnvError(f"{name}: unknown option {unknown[0]!r}: it takes "
                       f"{', '.join(sorted(common | set(module.OPTIONS)))}")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise EnvError(f"{name}: seed={seed!r} must be a whole number >= 0 or None")
    env_options = check_options(name, EnvOptions(**{k: v for k, v in options.items()
                                                    if k in common}))
    task = module.build(seed, env_options, **{k: v for k, v in options.items()
                                              if k in module.OPTIONS})
    physics = TwinPhysics.over(task.rig.executor)
    control_dt = env_options.substeps * physics.timestep()
    # Half an action short of the limit: dm-control compares a float step count with
    # time_limit / control_dt, which is then never rounded onto the wrong side.
    return TwinEnvironment(physics, task, time_limit=(task.step_limit - 0.5) * control_dt,
                           n_sub_steps=env_options.substeps, legacy_step=False)

