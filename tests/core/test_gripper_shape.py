"""Tests of twin.core.gripper_shape: the printed finger's boxes, notch and pad."""

import math

import numpy as np
import pytest

from twin import config
from twin.core import gripper_shape as gs


def test_the_notch_depth_follows_from_the_width_and_the_angle():
    width = config.FINGER_SIZE[0]
    half = math.radians(config.FINGER_NOTCH_ANGLE_DEG) / 2
    assert gs.notch_depth() == pytest.approx(width / 2 / math.tan(half))
    assert 0 < gs.notch_depth() < config.FINGER_SIZE[2]


def test_the_tip_and_the_pad_centre_along_the_finger():
    assert gs.tip_z() == pytest.approx(gs.FINGER_TOP_Z + config.FINGER_SIZE[1])
    assert gs.tip_z() - gs.pad_centre_z() == pytest.approx(config.FINGER_NOTCH_HEIGHT / 2)


def test_the_boxes_fill_the_finger_and_leave_the_inner_face_open():
    boxes = {b.name: b for b in gs.finger_boxes()}
    assert set(boxes) == {"upper", "pad_back", "pad_left", "pad_right"}
    width, length, depth = config.FINGER_SIZE
    for box in boxes.values():
        lo = np.array(box.pos) - np.array(box.half_size)
        hi = np.array(box.pos) + np.array(box.half_size)
        if box.yaw == 0.0:  # the axis-aligned boxes stay within the finger's block
            assert np.all(lo >= [-width / 2 - 1e-12, -1e-12, gs.FINGER_TOP_Z - 1e-12])
            assert np.all(hi <= [width / 2 + 1e-12, depth + 1e-12, gs.tip_z() + 1e-12])
    upper, back = boxes["upper"], boxes["pad_back"]
    # The upper part is set back from the inner face (y = 0) by the notch and the set-back.
    assert upper.pos[1] - upper.half_size[1] == pytest.approx(gs.notch_depth() + gs.UPPER_SETBACK)
    assert back.pos[2] == pytest.approx(gs.pad_centre_z())
    # The two notch faces mirror each other across x = 0.
    left, right = boxes["pad_left"], boxes["pad_right"]
    assert left.pos[0] == pytest.approx(-right.pos[0]) and left.pos[1] == pytest.approx(right.pos[1])
    assert left.yaw == pytest.approx(math.pi - right.yaw)


def test_box_quat_is_a_unit_rotation_about_z():
    box = gs.Box("b", (0.1, 0.1, 0.1), (0.0, 0.0, 0.0), yaw=0.5)
    w, x, y, z = box.quat()
    assert (x, y) == (0.0, 0.0)
    assert w == pytest.approx(math.cos(0.25)) and z == pytest.approx(math.sin(0.25))
