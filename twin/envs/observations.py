"""One observation of a task, as :mod:`twin.envs.spec` describes it.

The hand image comes from the project's renderer (:class:`twin.scenes.render.SceneRenderer`)
through the hand camera, at the task's image size, drawn with or without shadows (the
``shadows`` option: MuJoCo's shadow map is most of a small image's cost on a software renderer).
dm-control's ``Physics.render`` is not used: it draws everything MuJoCo draws, where the
project's renderer leaves out what a view cannot show, and it would keep GL contexts of its own.
"""

from __future__ import annotations

import collections

import mujoco
import numpy as np

from twin import config
from twin.envs.actions import tcp_pose
from twin.envs.options import EnvOptions
from twin.envs.rig import Rig


def hand_image(rig: Rig, options: EnvOptions) -> np.ndarray:
    """Render the hand camera at the options' size: (H, W, 3) uint8."""
    height, width = options.image_size
    renderer = rig.renderer.update("hand", width, height)
    renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = options.shadows
    return renderer.render().copy()


def observe(rig: Rig, options: EnvOptions, arm_error: np.ndarray,
            belief: config.BoardPose) -> collections.OrderedDict:
    """Return the observation: the hand image (if any), the arm, the gripper and the belief.

    Args:
        rig: The task's scene and machinery.
        options: The task's options.
        arm_error: The arm's positioning error this episode (the truth's; taken off the TCP).
        belief: The board pose the robot believes.
    """
    ex = rig.executor
    data = rig.scene.data
    q = ex.arm_q()
    out = collections.OrderedDict()
    if options.images:
        out["hand_image"] = hand_image(rig, options)
    out["joint_positions"] = q
    out["joint_velocities"] = data.qvel[ex.arm_dof].copy()
    out["gripper_opening"] = np.array([2.0 * ex.finger_opening()])
    out["tcp_pose"] = tcp_pose(rig.ik, q, arm_error)
    out["believed_board_pose"] = np.array([belief.x, belief.y, belief.z, belief.yaw])
    return out
