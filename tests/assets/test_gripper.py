"""Tests of twin.assets.gripper: the printed fingers on the Panda, and the gripper command."""

import mujoco
import pytest

from twin import config
from twin.assets import gripper
from twin.assets.panda import PANDA_XML, panda_dir
from twin.core.gripper_shape import finger_boxes, pad_centre_z


def test_ctrl_for_gap_maps_the_finger_travel_onto_0_to_255():
    assert gripper.ctrl_for_gap(0.0) == 0.0
    assert gripper.ctrl_for_gap(2 * gripper.FINGER_TRAVEL) == 255.0
    assert gripper.ctrl_for_gap(1.0) == 255.0 and gripper.ctrl_for_gap(-0.01) == 0.0
    assert gripper.ctrl_for_gap(config.GRIPPER_OPEN_WIDTH) == pytest.approx(
        config.GRIPPER_OPEN_WIDTH / 2 / gripper.FINGER_TRAVEL * 255)


def test_the_printed_fingers_replace_the_franka_fingers():
    spec = mujoco.MjSpec.from_file(str(panda_dir() / PANDA_XML))
    gripper.install_printed_fingers(spec)
    names = [box.name for box in finger_boxes()]
    for side in ("left_finger", "right_finger"):
        geoms = [g.name for g in spec.body(side).geoms]
        assert geoms == [f"{side}_{name}" for name in names]
        assert spec.site(f"{side}_pad").pos[2] == pytest.approx(pad_centre_z())
    assert spec.mesh("finger_0") is None and spec.mesh("finger_1") is None
    model = spec.compile()
    box = model.geom("left_finger_upper")
    assert box.friction[0] == config.FINGER_FRICTION
    assert box.type[0] == mujoco.mjtGeom.mjGEOM_BOX
