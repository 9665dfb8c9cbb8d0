"""Tests of twin.kinematics.model: the robot alone, without visual meshes, compiled once."""

import mujoco

from twin.assets import robot
from twin.assets.panda import panda_dir
from twin.kinematics.model import kinematic_model


def test_the_model_is_compiled_once_per_model_folder():
    a = kinematic_model()
    assert kinematic_model() is a
    assert kinematic_model(panda_dir()) is a  # the same folder, named


def test_the_model_has_the_arm_the_tcp_and_no_visual_meshes():
    model = kinematic_model()
    for joint in robot.ARM_JOINTS:
        assert model.joint(joint).id >= 0
    assert model.site(robot.TCP_SITE).id >= 0
    for g in range(model.ngeom):
        visual = model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0
        assert not (visual and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH)
    # The robot's base at the scene's origin.
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.body("link0").xpos.tolist() == [0.0, 0.0, 0.0]
