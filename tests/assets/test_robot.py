"""Tests of twin.assets.robot: the Panda with printed fingers, hand camera and TCP site."""

import mujoco
import numpy as np
import pytest

from twin import config
from twin.assets import robot
from twin.core.gripper_shape import pad_centre_z
from twin.core.transforms import Rotation


@pytest.fixture(scope="module")
def model():
    return robot.panda_spec().compile()


def test_the_hand_camera_is_the_real_hand_eye_transform_in_the_hand_frame():
    pos, rot = robot.hand_eye_in_hand()
    assert np.allclose(rot.T @ rot, np.eye(3)) and np.linalg.det(rot) == pytest.approx(1.0)
    # Undo the hand's turn against the flange: the SPEC's translation in the flange frame.
    to_flange = Rotation.from_euler("z", robot.HAND_YAW_FROM_FLANGE_DEG, degrees=True)
    np.testing.assert_allclose(to_flange.apply(pos), config.HAND_EYE_TRANSLATION, atol=1e-12)
    cv_in_flange = to_flange.as_matrix() @ rot @ robot.CV_TO_MUJOCO
    euler = Rotation.from_matrix(cv_in_flange).as_euler("ZXY", degrees=True)
    np.testing.assert_allclose(euler, config.HAND_EYE_EULER_ZXY_DEG, atol=1e-9)


def test_the_tcp_is_between_the_pads_on_the_hand_axis():
    tcp = robot.tcp_in_hand()
    assert tcp[:2].tolist() == [0.0, 0.0]
    assert tcp[2] == pytest.approx(robot.FINGER_MOUNT_Z + pad_centre_z())


def test_the_spec_compiles_with_the_camera_the_sites_and_no_keyframes(model):
    assert model.nkey == 0
    cam = model.camera(robot.HAND_CAMERA)
    assert cam.fovy[0] == pytest.approx(config.CAMERA_FOVY_DEG)
    np.testing.assert_array_equal(model.cam_resolution[cam.id],
                                  [config.CAMERA_WIDTH, config.CAMERA_HEIGHT])
    for site in (robot.HAND_CAMERA_SITE, robot.TCP_SITE):
        assert model.site(site).id >= 0
    for joint in robot.ARM_JOINTS:
        assert model.joint(joint).id >= 0
    assert model.actuator(robot.GRIPPER_ACTUATOR).id >= 0
    # The base is turned to face +y: link0's quaternion is a 90 deg turn about z.
    w, x, y, z = model.body("link0").quat
    assert (abs(w), x, y, abs(z)) == pytest.approx((np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)))


def test_the_kinematic_spec_drops_the_visual_meshes(model):
    bare = robot.panda_spec(visual=False).compile()
    visual = [g for g in range(model.ngeom)
              if model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0
              and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    assert visual and bare.ngeom == model.ngeom - len(visual)
    assert bare.nmesh < model.nmesh
    assert bare.site(robot.TCP_SITE).id >= 0 and bare.camera(robot.HAND_CAMERA).id >= 0
