"""Tests of twin.core.motion_config: the twin's motion numbers derive from the real robot's."""

import math

import pytest

from twin import config
from twin.core import motion_config as mc


def test_the_real_grasp_height_is_the_approach_less_the_descent():
    assert mc.REAL_GRASP_FLANGE_HEIGHT == pytest.approx(0.25 - 0.095)
    assert mc.REAL_GRASP_FLANGE_HEIGHT == pytest.approx(config.APPROACH_HEIGHT
                                                        - config.GRASP_HEIGHT)


def test_the_twins_lifts_are_the_real_robots_offsets():
    assert mc.APPROACH_CLEARANCE == config.GRASP_HEIGHT
    assert mc.SLIDE_LIFT == pytest.approx(0.005)  # 0.16 - 0.155
    # The SPEC's 0.16 m slide height rounds the code's grasp height + Z_DROP (0.159 m).
    assert round(mc.REAL_GRASP_FLANGE_HEIGHT + mc.REAL_SLIDE_LIFT_CODE, 2) == config.SLIDE_HEIGHT
    assert 0 < mc.RELEASE_LIFT < mc.SLIDE_LIFT < mc.APPROACH_CLEARANCE
    assert mc.PAD_HALF_HEIGHT == pytest.approx(config.FINGER_NOTCH_HEIGHT / 2)


def test_the_hand_closes_along_a_diagonal_and_the_posture_is_the_pandas_ready():
    assert math.degrees(mc.HAND_YAW) == pytest.approx(45.0)
    assert len(mc.NOMINAL_ARM_QPOS) == 7
    q = mc.NOMINAL_ARM_QPOS
    assert q[3] == pytest.approx(-3 * math.pi / 4, abs=1e-6)
    assert q[5] == pytest.approx(math.pi / 2, abs=1e-6)
    assert q[6] == pytest.approx(math.pi / 4, abs=1e-6)


def test_tolerances_and_gripper_numbers_are_consistent():
    assert mc.GRASP_FORCE == 10.0  # the real robot's GraspGoal(force=10)
    assert 0 < mc.LINE_TOLERANCE < mc.LINE_SAMPLE_SPACING
    assert 0 < mc.LIMIT_MARGIN < 1
    assert mc.DISPLACEMENT_TOLERANCE < mc.PLACE_TOLERANCE < config.SQUARE_SIZE / 2
    assert mc.GRASP_GAP_TOLERANCE < config.GRIPPER_OPEN_WIDTH
    assert 0 < mc.GRIPPER_SETTLE_SPEED < mc.GRIPPER_SPEED
    assert mc.WAYPOINT_SETTLE < mc.SETTLE_TIMEOUT
