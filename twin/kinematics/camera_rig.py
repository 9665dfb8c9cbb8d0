"""The hand camera at a jittered view: arm joint angles for a small shift and turn of a view.

The camera is the robot's hand camera, so a camera pose is an arm configuration: the data
generator's labels carry joint angles that put the camera where the image was taken.
:class:`CameraRig` starts from a view's arm configuration
(:func:`twin.kinematics.views.view_arm_qpos`) and takes :data:`STEPS` Gauss-Newton steps on the
camera site's Jacobian (``mj_jacSite``) towards the requested pose (a world-frame shift of the
camera centre and a rotation about world axes), within the joint limits.

Why this is not a mink solve like the rest of :mod:`twin.kinematics`: the synthetic data sets'
bytes depend on these exact joint angles (a data set made with the same seed must stay
byte-identical), and the jitter is millimetres and a few degrees from an already solved view,
where three cheap least-squares steps on the full scene's model converge without the tasks,
limits and quadratic program of a mink solve.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Protocol

import mujoco
import numpy as np

from twin.assets import robot
from twin.core.transforms import Rotation
from twin.kinematics import views

#: Gauss-Newton steps towards a requested camera pose (the jitter is small; three, kept for
#: byte-identical data sets).
STEPS = 3


class CameraTarget(Protocol):
    """Where the hand camera should be (e.g. :class:`twin.datagen.randomize.CameraRequest`).

    Attributes:
        view: A robot view (:data:`twin.kinematics.views.ROBOT_VIEWS`).
        shift: World-frame shift (m) of the camera centre from the view's.
        turn: Rotation vector (rad, world axes) applied to the view's camera orientation.
    """

    view: str
    shift: Sequence[float]
    turn: Sequence[float]


class CameraRig:
    """Puts the hand camera at a requested pose by moving the arm of a model.

    Args:
        model: A compiled model with the Panda of :mod:`twin.assets.robot` in it.
        data: Its data (changed in place).
        prefix: The prefix of the Panda's names in the model (a scene's ``PANDA_PREFIX``).
        panda_path: The Panda model directory the views are solved with (None: the default).
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, *, prefix: str = "",
                 panda_path: str | os.PathLike | None = None):
        self.model = model
        self.data = data
        self.panda_path = panda_path
        self._site = model.site(prefix + robot.HAND_CAMERA_SITE).id
        joints = [model.joint(prefix + name) for name in robot.ARM_JOINTS]
        self._qadr = np.array([j.qposadr[0] for j in joints])
        self._dadr = np.array([j.dofadr[0] for j in joints])
        self._range = np.array([j.range for j in joints])
        self._nominal: dict[str, np.ndarray] = {}

    def _site_pose(self) -> tuple[np.ndarray, np.ndarray]:
        data = self.data
        return data.site_xpos[self._site].copy(), data.site_xmat[self._site].reshape(3, 3).copy()

    def _set_arm(self, q: np.ndarray) -> None:
        data = self.data
        data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.model, data)
        mujoco.mj_comPos(self.model, data)

    def nominal_qpos(self, view: str) -> np.ndarray:
        """Return the arm joint angles of a robot view (cached)."""
        if view not in self._nominal:
            self._nominal[view] = views.view_arm_qpos(view, self.panda_path)
        return self._nominal[view]

    def solve(self, request: CameraTarget) -> np.ndarray:
        """Move the arm so that the hand camera takes the requested pose; return the 7 angles.

        The ``data`` holds the new arm angles and its kinematics are updated; the caller runs
        ``mj_forward`` before rendering.
        """
        q = self.nominal_qpos(request.view).copy()
        self._set_arm(q)
        p0, R0 = self._site_pose()
        p_goal = p0 + np.asarray(request.shift)
        R_goal = Rotation.from_rotvec(request.turn).as_matrix() @ R0
        jacp = np.zeros((3, self.model.nv))
        jacr = np.zeros((3, self.model.nv))
        for _ in range(STEPS):
            p, R = self._site_pose()
            error = np.concatenate([p_goal - p, Rotation.from_matrix(R_goal @ R.T).as_rotvec()])
            mujoco.mj_jacSite(self.model, self.data, jacp, jacr, self._site)
            J = np.vstack([jacp[:, self._dadr], jacr[:, self._dadr]])
            q = np.clip(q + np.linalg.lstsq(J, error, rcond=None)[0], self._range[:, 0],
                        self._range[:, 1])
            self._set_arm(q)
        return q
