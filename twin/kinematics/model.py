"""The robot-only kinematic model: the Panda of :mod:`twin.assets.robot` without visual meshes.

Inverse kinematics needs the arm's joints, sites and collision geometry, not the scene around
it: the model is cheap to compile and compiled once per Panda model directory and process. Its
world frame is the scene's (the robot's base stands at the scene's origin).
"""

from __future__ import annotations

import functools
import os

import mujoco

from twin.assets.panda import panda_dir
from twin.assets.robot import panda_spec


@functools.lru_cache(maxsize=4)
def _kinematic_model(model_dir: str) -> mujoco.MjModel:
    return panda_spec(model_dir, visual=False).compile()


def kinematic_model(path: str | os.PathLike | None = None) -> mujoco.MjModel:
    """Return the robot alone, without visual meshes (compiled once per process)."""
    return _kinematic_model(str(panda_dir(path)))
