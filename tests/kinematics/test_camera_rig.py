"""The hand camera moved by a few millimetres from a view (twin.kinematics.camera_rig)."""

from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from twin.assets import robot
from twin.core.transforms import Rotation
from twin.kinematics.camera_rig import CameraRig
from twin.kinematics.model import kinematic_model


@pytest.mark.parametrize("view", ["ready", "hover"])
def test_a_small_shift_and_turn_is_reached_within_the_joint_limits(view):
    model = kinematic_model()
    data = mujoco.MjData(model)
    rig = CameraRig(model, data)
    site = model.site(robot.HAND_CAMERA_SITE).id
    shift, turn = np.array([0.004, -0.003, 0.002]), np.array([0.01, -0.02, 0.015])
    q = rig.solve(SimpleNamespace(view=view, shift=list(shift), turn=list(turn)))
    p, R = data.site_xpos[site].copy(), data.site_xmat[site].reshape(3, 3).copy()
    # The view's own camera pose, from its arm configuration.
    data.qpos[:7] = rig.nominal_qpos(view)
    mujoco.mj_kinematics(model, data)
    p0, R0 = data.site_xpos[site].copy(), data.site_xmat[site].reshape(3, 3).copy()
    assert np.linalg.norm(p - (p0 + shift)) < 1e-6
    R_goal = Rotation.from_rotvec(turn).as_matrix() @ R0
    assert np.linalg.norm(Rotation.from_matrix(R_goal @ R.T).as_rotvec()) < 1e-6
    lower, upper = model.jnt_range[:7].T
    assert np.all(q >= lower) and np.all(q <= upper)
