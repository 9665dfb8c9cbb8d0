"""What the tasks observe and take: their ``dm_env`` specs.

Observations (a dict, every array float64 except the image):

* ``hand_image``: (H, W, 3) uint8, the hand camera (absent with ``images=False``);
* ``joint_positions``, ``joint_velocities``: (7,) the arm's joints (rad, rad/s);
* ``gripper_opening``: (1,) the gap between the fingers' inner faces (m);
* ``tcp_pose``: (4,) where the robot believes its TCP is, world (x, y, z) and the yaw of the
  fingers' closing axis (m, rad): its forward kinematics of the joints, less nothing it cannot
  know (the arm's absolute positioning error is the truth's, not part of this);
* ``believed_board_pose``: (4,) the board's (x, y, z, yaw) as the robot localized it (m, rad):
  its belief (:mod:`twin.closedloop.belief`), never the simulator's truth.

Actions (one float64 array, every entry bounded):

* ``ee_delta``: (5,) TCP translation (dx, dy, dz) in the world (m, at most :data:`MAX_STEP` a
  component an action), the yaw change of the fingers (rad, at most :data:`MAX_YAW_STEP`) and the
  gripper command, the hand pointing down;
* ``joint``: (8,) the 7 arm joint position targets (rad, within the actuators' ranges) and the
  gripper command.

The gripper command is the fraction of the full opening (:data:`twin.config.GRIPPER_OPEN_WIDTH`)
the fingers are commanded to: 1 open, 0 closed with the grasp's force limit.
"""

from __future__ import annotations

import collections

import numpy as np
from dm_env import specs

from twin.envs.options import EnvOptions

#: m: largest TCP translation per axis in one ``ee_delta`` action (0.5 m/s at 25 Hz).
MAX_STEP = 0.02
#: rad: largest yaw change of the hand in one ``ee_delta`` action.
MAX_YAW_STEP = 0.1
#: The vector observations and their shapes.
VECTORS = {"joint_positions": (7,), "joint_velocities": (7,), "gripper_opening": (1,),
           "tcp_pose": (4,), "believed_board_pose": (4,)}


def observation_spec(options: EnvOptions) -> collections.OrderedDict:
    """Return the observation spec of a task with these options."""
    out = collections.OrderedDict()
    if options.images:
        height, width = options.image_size
        out["hand_image"] = specs.BoundedArray((height, width, 3), np.uint8, 0, 255,
                                               name="hand_image")
    for name, shape in VECTORS.items():
        out[name] = specs.Array(shape, np.float64, name=name)
    return out


def action_spec(mode: str, joint_low: np.ndarray, joint_high: np.ndarray) -> specs.BoundedArray:
    """Return the action spec of a mode.

    Args:
        mode: ``ee_delta`` or ``joint``.
        joint_low, joint_high: The arm actuators' control ranges (7,), for ``joint``.
    """
    if mode == "ee_delta":
        high = np.array([MAX_STEP, MAX_STEP, MAX_STEP, MAX_YAW_STEP, 1.0])
        low = -high
        low[4] = 0.0
        return specs.BoundedArray((5,), np.float64, low, high, name="ee_delta")
    low = np.append(np.asarray(joint_low, dtype=float), 0.0)
    high = np.append(np.asarray(joint_high, dtype=float), 1.0)
    return specs.BoundedArray((8,), np.float64, low, high, name="joint")
