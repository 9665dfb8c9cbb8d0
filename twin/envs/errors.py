"""Errors of the RL environments: an unknown task, an option it does not take or a bad value."""

from twin.errors import TwinError


class EnvError(TwinError, ValueError):
    """A task name or an option of :func:`twin.envs.make` that cannot be used; the message is one
    line naming the task, the option and what it takes."""
