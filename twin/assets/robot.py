"""The Panda with printed fingers, hand camera and TCP site: the robot as the twin uses it.

:func:`panda_spec` loads the Menagerie model from :mod:`twin.assets.panda`, replaces the Franka
fingers by the printed ones (:mod:`twin.assets.gripper`), adds the hand camera (the ZED2) at the
real robot's hand-eye transform and a TCP site between the finger pads. The robot alone, without
visual meshes, for inverse kinematics is :func:`twin.kinematics.model.kinematic_model`.
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from twin import config
from twin.assets import gripper
from twin.assets.panda import PANDA_XML, panda_dir
from twin.core.gripper_shape import pad_centre_z

#: Arm joint names in the Menagerie model, base to flange.
ARM_JOINTS = tuple(f"joint{i}" for i in range(1, 8))
#: Gripper actuator of the Menagerie model (0-255 maps to a finger travel of 0-40 mm).
GRIPPER_ACTUATOR = "actuator8"
#: The Menagerie "home" keyframe of the arm (rad).
HOME_QPOS = (0.0, 0.0, 0.0, -1.57079, 0.0, 1.57079, -0.7853)
#: Finger body origin along the hand axis in the Menagerie model (m).
FINGER_MOUNT_Z = 0.0584
#: The Menagerie hand body is turned by -45 deg about z against the flange (franka_ros).
HAND_YAW_FROM_FLANGE_DEG = -45.0
#: The Menagerie arm reaches along its base's +x; the twin turns the base so it faces +y, the board.
BASE_YAW_DEG = 90.0
#: Name of the camera on the hand, of its site, and of the TCP site.
HAND_CAMERA = "hand"
HAND_CAMERA_SITE = "hand_camera"
TCP_SITE = "tcp"

# MuJoCo cameras look along -z with y up; OpenCV's optical frame looks along +z with y down.
CV_TO_MUJOCO = np.diag([1.0, -1.0, -1.0])


def hand_eye_in_hand() -> tuple[np.ndarray, np.ndarray]:
    """Return the hand camera's pose in the Menagerie ``hand`` body frame.

    The real robot's hand-eye transform (config.HAND_EYE_*) is given in the flange frame in
    OpenCV's optical convention; the hand body is turned against the flange, and MuJoCo's camera
    frame flips y and z.

    Returns:
        (position (3,), rotation matrix (3, 3)) of the MuJoCo camera frame in the hand frame.
    """
    r_flange_cv = Rotation.from_euler("ZXY", config.HAND_EYE_EULER_ZXY_DEG, degrees=True)
    r_hand_flange = Rotation.from_euler("z", -HAND_YAW_FROM_FLANGE_DEG, degrees=True)
    pos = r_hand_flange.apply(np.array(config.HAND_EYE_TRANSLATION))
    rot = (r_hand_flange * r_flange_cv).as_matrix() @ CV_TO_MUJOCO
    return pos, rot


def tcp_in_hand() -> np.ndarray:
    """Return the TCP (between the finger pads' centres) in the hand frame."""
    return np.array([0.0, 0.0, FINGER_MOUNT_Z + pad_centre_z()])


def _mat_to_quat(mat: np.ndarray) -> np.ndarray:
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(mat).ravel())
    return quat


def panda_spec(path: str | os.PathLike | None = None, *, visual: bool = True) -> mujoco.MjSpec:
    """Load the Panda with printed fingers, hand camera and TCP site, ready to attach.

    Args:
        path: A Panda model directory given by the user (see :func:`twin.assets.panda.panda_dir`).
        visual: Keep the visual meshes (False gives a kinematic model that compiles fast).
    """
    model_dir = panda_dir(path)
    spec = mujoco.MjSpec.from_file(str(Path(model_dir) / PANDA_XML))
    assets = Path(model_dir) / "assets"
    for mesh in spec.meshes:  # absolute paths survive attaching into another spec
        mesh.file = str(assets / mesh.file)
    for key in list(spec.keys):
        spec.delete(key)
    gripper.install_printed_fingers(spec)
    spec.body("link0").quat = _mat_to_quat(Rotation.from_euler("z", BASE_YAW_DEG, degrees=True).as_matrix())
    if not visual:
        for geom in list(spec.geoms):
            if geom.contype == 0 and geom.conaffinity == 0 and geom.type == mujoco.mjtGeom.mjGEOM_MESH:
                spec.delete(geom)
        used = {g.meshname for g in spec.geoms}
        for mesh in list(spec.meshes):
            if mesh.name not in used:
                spec.delete(mesh)
    hand = spec.body("hand")
    pos, rot = hand_eye_in_hand()
    quat = _mat_to_quat(rot)
    hand.add_camera(name=HAND_CAMERA, pos=pos, quat=quat, fovy=config.CAMERA_FOVY_DEG,
                    resolution=[config.CAMERA_WIDTH, config.CAMERA_HEIGHT])
    hand.add_site(name=HAND_CAMERA_SITE, pos=pos, quat=quat, size=[0.005] * 3, group=5)
    hand.add_site(name=TCP_SITE, pos=tcp_in_hand(), size=[0.003] * 3, group=5)
    return spec

