"""The named robot views: where the hand camera is in the robot's hover, ready and side poses.

A view is defined by a target pose of the hand camera (pure geometry, :func:`view_target`); the
arm configuration that puts the camera there is solved with mink (:func:`view_arm_qpos`), and
:func:`hand_camera_pose` gives the camera's pose for arm joint angles. The scenes place their
fixed camera of each view's name where the hand camera is in that view's configuration, so a
fixed view and the hand camera in that pose render the same image; the robot and the data
generator start from the same configurations.
"""

from __future__ import annotations

import functools
import os

import mujoco
import numpy as np

from twin import config
from twin.assets import robot
from twin.core.transforms import look_at_mujoco, make_transform
from twin.errors import UnknownViewError
from twin.kinematics.errors import UnreachablePoseError
from twin.kinematics.ik import solve_site_pose
from twin.kinematics.model import kinematic_model

#: Views that the robot's hand camera takes in a pose of its own.
ROBOT_VIEWS = ("hover", "ready", "side_left", "side_right")
#: The re-capture views: the ready view moved sideways.
SIDE_VIEWS = ("side_left", "side_right")


def view_target(view: str, pose: config.BoardPose = config.BoardPose()) -> np.ndarray:
    """Return the 4x4 world pose of the (MuJoCo) camera frame for a robot view.

    ``hover``: above the board centre (shifted along x, away from the finger in the image),
    looking straight down, image up towards rank 8.
    ``ready``: low, on the robot's side of the board, looking at the board.
    ``side_left`` / ``side_right``: the ready view moved along x, for re-capture.

    Raises:
        UnknownViewError: For a name that is not a robot view.
    """
    if view == "hover":
        position = np.array([pose.x + config.HOVER_CAMERA_SHIFT_X, pose.y,
                             pose.z + config.HOVER_CAMERA_HEIGHT])
        return make_transform(look_at_mujoco(position, position - [0, 0, 1.0]), position)
    ready = np.array(config.READY_CAMERA_POSITION)
    target = np.array(config.READY_CAMERA_TARGET)
    shifts = {"ready": 0.0, "side_left": -config.SIDE_VIEW_OFFSET,
              "side_right": config.SIDE_VIEW_OFFSET}
    if view not in shifts:
        raise UnknownViewError(f"unknown view {view!r}: choose one of {', '.join(ROBOT_VIEWS)}")
    position = ready + [shifts[view], 0.0, 0.0]
    return make_transform(look_at_mujoco(position, target), position)


#: Start configurations tried in turn by the view IK (differential IK can stall at joint limits).
IK_SEEDS = (
    robot.HOME_QPOS,
    (0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.785),
    (0.0, 0.3, 0.0, -1.8, 0.0, 2.4, 0.785),
)


@functools.lru_cache(maxsize=32)
def _view_arm_qpos(view: str, model_dir: str | None) -> tuple[float, ...]:
    model = kinematic_model(model_dir)
    error: UnreachablePoseError | None = None
    seeds = IK_SEEDS
    if view in SIDE_VIEWS:  # the arm moved a little from its ready pose: start from there
        seeds = (_view_arm_qpos("ready", model_dir),) + IK_SEEDS
    for seed in seeds:
        q0 = np.zeros(model.nq)
        q0[:7] = seed
        try:
            result = solve_site_pose(model, robot.HAND_CAMERA_SITE, view_target(view), q0,
                                     posture_cost=1e-4, max_iterations=800)
        except UnreachablePoseError as exc:
            error = exc
            continue
        return tuple(result.qpos[:7])
    raise UnreachablePoseError(f"view {view!r} is out of the arm's reach: {error}")


def view_arm_qpos(view: str, path: str | os.PathLike | None = None) -> np.ndarray:
    """Return the 7 arm joint angles that put the hand camera at a robot view (cached).

    Raises:
        UnknownViewError: For a name that is not a robot view.
        twin.kinematics.errors.UnreachablePoseError: If the arm cannot reach the view.
    """
    if view not in ROBOT_VIEWS:
        raise UnknownViewError(
            f"{view!r} is not a robot pose: choose one of {', '.join(ROBOT_VIEWS)}")
    return np.array(_view_arm_qpos(view, None if path is None else str(path)))


def hand_camera_pose(arm_qpos: np.ndarray, path: str | os.PathLike | None = None) -> np.ndarray:
    """Return the 4x4 world pose of the hand camera (MuJoCo frame) for arm joint angles."""
    model = kinematic_model(path)
    data = mujoco.MjData(model)
    data.qpos[:7] = arm_qpos
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    cam = data.cam(robot.HAND_CAMERA)
    return make_transform(cam.xmat.reshape(3, 3).copy(), cam.xpos.copy())
