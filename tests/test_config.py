"""Tests of twin.config: the real robot's numbers agree with the SPEC and with each other.

Every expected value below is the SPEC's figure (shared/SPEC.md), written in the SPEC's own units,
not a copy of config.py: a changed number in config.py fails here unless the SPEC says so.
"""

import math

import chess
import numpy as np
import pytest

from twin import config

MM = 1e-3


def test_the_board_is_the_playing_area_and_two_borders():
    assert config.BOARD_SIZE == pytest.approx(480 * MM)  # SPEC: 480 x 480 mm
    assert config.SQUARE_SIZE == pytest.approx(50 * MM)
    assert config.PLAYING_AREA == pytest.approx(8 * config.SQUARE_SIZE)
    assert config.BORDER == pytest.approx(40 * MM)  # SPEC: 40 mm each side
    assert config.BOARD_SIZE == pytest.approx(config.PLAYING_AREA + 2 * config.BORDER)
    assert config.BOARD_NEAR_EDGE_FROM_BASE == pytest.approx(160 * MM)
    assert config.BOARD_FAR_RANK_LIMIT == pytest.approx(650 * MM)


def test_the_markers_are_the_specs_and_fit_in_their_corner_patches():
    assert config.ARUCO_DICT == "DICT_4X4_50"
    assert config.MARKER_IDS == {"a1": 1, "h1": 2, "h8": 3, "a8": 4}
    assert config.MARKER_SIZE == pytest.approx(25 * MM)
    # Centred in the border's corner patch, the marker lies wholly on the border.
    assert config.MARKER_CENTRE_FROM_EDGE == pytest.approx(config.BORDER / 2)
    assert config.MARKER_CENTRE_FROM_EDGE - config.MARKER_SIZE / 2 > 0
    assert config.MARKER_CENTRE_FROM_EDGE + config.MARKER_SIZE / 2 < config.BORDER


def test_piece_dimensions_are_height_then_base_width_pawn_to_king():
    spec_mm = {chess.PAWN: (40, 20), chess.ROOK: (44, 30), chess.KNIGHT: (52, 30),
               chess.BISHOP: (58, 30), chess.QUEEN: (68, 36), chess.KING: (78, 40)}
    assert set(config.PIECE_DIMENSIONS) == set(chess.PIECE_TYPES)
    for piece_type, (height, width) in spec_mm.items():
        assert config.PIECE_DIMENSIONS[piece_type] == pytest.approx((height * MM, width * MM))
    heights = [config.PIECE_DIMENSIONS[t][0] for t in chess.PIECE_TYPES]
    # Every piece is taller than wide (the order is (height, width), not the reverse).
    assert all(h > w for h, w in config.PIECE_DIMENSIONS.values())
    assert min(heights) == config.PIECE_DIMENSIONS[chess.PAWN][0]
    assert max(heights) == config.PIECE_DIMENSIONS[chess.KING][0]
    # Every base fits within a square.
    assert all(w < config.SQUARE_SIZE for _, w in config.PIECE_DIMENSIONS.values())


def test_the_camera_is_the_zed2_at_hd1080():
    assert (config.CAMERA_WIDTH, config.CAMERA_HEIGHT) == (1920, 1080)
    assert config.CAMERA_FOVY_DEG == pytest.approx(54.0)
    intr = config.CameraIntrinsics()
    assert intr.fovx_deg == pytest.approx(85.0, abs=2.0)  # SPEC: roughly 85 deg horizontal
    assert config.LOCALIZATION_CAPTURES == 5


def test_the_hand_eye_transform_is_the_real_robots():
    assert config.HAND_EYE_EULER_ZXY_DEG == pytest.approx((45.0, 2.5, 0.0))
    assert config.HAND_EYE_TRANSLATION == pytest.approx((-0.06, -0.06, 0.02))
    # The camera sits a few centimetres off the flange axis, not metres.
    assert 0.05 < float(np.linalg.norm(config.HAND_EYE_TRANSLATION)) < 0.1


def test_the_motion_and_gripper_numbers_are_the_specs():
    assert (config.APPROACH_HEIGHT, config.GRASP_HEIGHT, config.SLIDE_HEIGHT) == \
        pytest.approx((0.25, 0.095, 0.16))
    assert config.GRIPPER_OPEN_WIDTH == pytest.approx(35 * MM)
    assert config.FINGER_SIZE == pytest.approx((25 * MM, 79.7 * MM, 21 * MM))
    assert config.JOINT_VELOCITY_LIMITS == pytest.approx((2.175,) * 4 + (2.61,) * 3)
    assert config.JOINT_ACCELERATION_LIMITS == pytest.approx((15, 7.5, 10, 12.5, 15, 20, 20))
    assert config.CARTESIAN_VELOCITY_LIMIT == pytest.approx(1.7)
    assert len(config.JOINT_JERK_LIMITS) == 7
    # The open fingers pass the widest base held at its grip band; a king's base is wider.
    assert config.GRIPPER_OPEN_WIDTH < config.PIECE_DIMENSIONS[chess.KING][1]


def test_the_default_board_pose_puts_its_near_edge_where_the_spec_says():
    pose = config.BoardPose()
    assert pose.y - config.BOARD_SIZE / 2 == pytest.approx(config.BOARD_NEAR_EDGE_FROM_BASE)
    assert (pose.x, pose.yaw, pose.z) == (0.0, 0.0, config.BOARD_THICKNESS)
    assert pose.y + config.PLAYING_AREA / 2 <= config.BOARD_FAR_RANK_LIMIT
    with pytest.raises(AttributeError):
        pose.x = 1.0  # frozen


def test_intrinsics_are_a_centred_square_pixel_pinhole():
    intr = config.CameraIntrinsics(640, 480, 60.0)
    K = intr.matrix()
    assert K[0, 0] == K[1, 1] == pytest.approx(240 / math.tan(math.radians(30)))
    assert (K[0, 2], K[1, 2]) == (319.5, 239.5)
    np.testing.assert_array_equal(K[2], [0.0, 0.0, 1.0])
    # fovx and fovy are the same camera: tan(fovx/2) / tan(fovy/2) is the aspect ratio.
    ratio = math.tan(math.radians(intr.fovx_deg) / 2) / math.tan(math.radians(intr.fovy_deg) / 2)
    assert ratio == pytest.approx(640 / 480)
