"""The hand camera at a jittered view: arm joint angles for a small shift and turn of a view.

The camera is the robot's hand camera, so a camera pose is an arm configuration: the labels
carry joint angles that put the camera where the image was taken. :class:`CameraRig` starts
from a view's arm configuration (:func:`twin.scenes.views.view_arm_qpos`) and takes a few
Gauss-Newton steps on the camera site's Jacobian towards the requested pose (a world-frame shift
of the camera centre and a rotation about world axes), within the joint limits.
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from twin.datagen.randomize import CameraRequest
from twin.scenes import robot, views
from twin.scenes.builder import PANDA_PREFIX, TwinScene

#: Gauss-Newton steps towards a requested camera pose (the jitter is small: 2 are plenty).
STEPS = 3


class CameraRig:
    """Puts the hand camera at a requested pose by moving the arm.

    Args:
        scene: The scene whose arm is moved (its ``data`` is changed in place).
    """

    def __init__(self, scene: TwinScene):
        self.scene = scene
        model = scene.model
        self._site = model.site(PANDA_PREFIX + robot.HAND_CAMERA_SITE).id
        joints = [model.joint(PANDA_PREFIX + name) for name in robot.ARM_JOINTS]
        self._qadr = np.array([j.qposadr[0] for j in joints])
        self._dadr = np.array([j.dofadr[0] for j in joints])
        self._range = np.array([j.range for j in joints])
        self._nominal: dict[str, np.ndarray] = {}

    def _site_pose(self) -> tuple[np.ndarray, np.ndarray]:
        data = self.scene.data
        return data.site_xpos[self._site].copy(), data.site_xmat[self._site].reshape(3, 3).copy()

    def _set_arm(self, q: np.ndarray) -> None:
        data = self.scene.data
        data.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.scene.model, data)
        mujoco.mj_comPos(self.scene.model, data)

    def nominal_qpos(self, view: str) -> np.ndarray:
        """Return the arm joint angles of a robot view (cached)."""
        if view not in self._nominal:
            self._nominal[view] = views.view_arm_qpos(view, self.scene.config.panda_path)
        return self._nominal[view]

    def solve(self, request: CameraRequest) -> np.ndarray:
        """Move the arm so that the hand camera takes the requested pose; return the 7 angles.

        The scene's ``data`` holds the new arm angles and its kinematics are updated; the caller
        runs ``mj_forward`` before rendering.
        """
        q = self.nominal_qpos(request.view).copy()
        self._set_arm(q)
        p0, R0 = self._site_pose()
        p_goal = p0 + np.asarray(request.shift)
        R_goal = Rotation.from_rotvec(request.turn).as_matrix() @ R0
        jacp = np.zeros((3, self.scene.model.nv))
        jacr = np.zeros((3, self.scene.model.nv))
        for _ in range(STEPS):
            p, R = self._site_pose()
            error = np.concatenate([p_goal - p, Rotation.from_matrix(R_goal @ R.T).as_rotvec()])
            mujoco.mj_jacSite(self.scene.model, self.scene.data, jacp, jacr, self._site)
            J = np.vstack([jacp[:, self._dadr], jacr[:, self._dadr]])
            q = np.clip(q + np.linalg.lstsq(J, error, rcond=None)[0], self._range[:, 0],
                        self._range[:, 1])
            self._set_arm(q)
        return q
