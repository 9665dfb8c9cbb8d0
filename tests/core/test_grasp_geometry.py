"""Tests of twin.core.grasp_geometry and twin.core.gripper_shape: where and how wide the fingers grip."""

from __future__ import annotations

import math

import chess
import numpy as np
import pytest

from twin import config
from twin.core import gripper_shape, hop, motion_config, piece_shapes
from twin.core.grasp_geometry import (
    approach_height,
    base_disk_top,
    closed_footprint_radius,
    expected_opening,
    finger_opening,
    grasp_height,
    grip_radius,
    open_finger_clearance,
    pad_span,
    release_height,
    slide_clearance,
    slide_height,
    stem_opening,
)

MM = 1e-3


def test_the_pawn_grip_radius_is_below_half_the_open_width() -> None:
    assert grip_radius(chess.PAWN) == pytest.approx(piece_shapes.grip_band(chess.PAWN).radius)
    assert grip_radius(chess.PAWN) < config.GRIPPER_OPEN_WIDTH / 2 - 5 * MM


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_every_piece_fits_between_the_open_fingers_and_is_gripped(piece_type: int) -> None:
    band = piece_shapes.grip_band(piece_type)
    assert band.radius <= grip_radius(piece_type) < config.GRIPPER_OPEN_WIDTH / 2
    # The fingers close from the open width onto the piece: stem first, wider parts no closer.
    assert 0 < stem_opening(piece_type) <= expected_opening(piece_type)
    assert expected_opening(piece_type) < config.GRIPPER_OPEN_WIDTH / 2


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_the_pad_clears_the_base_disk_and_stays_below_the_top(piece_type: int) -> None:
    height, _ = config.PIECE_DIMENSIONS[piece_type]
    low, high = pad_span(piece_type)
    assert high - low == pytest.approx(config.FINGER_NOTCH_HEIGHT)
    assert low >= base_disk_top(piece_type) + motion_config.BASE_DISK_CLEARANCE - 1e-12
    assert high < height
    assert grasp_height(piece_type) == pytest.approx((low + high) / 2)
    # Release, slide and approach heights stack up above the grasp height, in that order.
    assert grasp_height(piece_type) < release_height(piece_type) < slide_height(piece_type)
    assert slide_height(piece_type) < approach_height(piece_type)


def test_the_opening_closes_on_a_cylinder_as_the_notch_formula_says() -> None:
    half_angle = math.radians(config.FINGER_NOTCH_ANGLE_DEG) / 2
    for radius in (0.006, 0.008, 0.0105, 0.0121):
        q = finger_opening(radius)
        assert q + gripper_shape.notch_depth() == pytest.approx(radius / math.sin(half_angle))
        # In the finger frame the piece's axis is at y = -q; it must touch both notch faces.
        axis = np.array([0.0, -q])
        for box in gripper_shape.finger_boxes():
            if not box.name.startswith("pad_") or box.name == "pad_back":
                continue
            along = np.array([math.cos(box.yaw), math.sin(box.yaw)])
            across = np.array([-math.sin(box.yaw), math.cos(box.yaw)])
            offset = axis - np.array(box.pos[:2])
            gap = abs(offset @ across) - box.half_size[1]  # to the plate's face
            assert gap == pytest.approx(radius, abs=1e-9), box.name
            assert abs(offset @ along) <= box.half_size[0]  # the touch point lies on the face
    assert finger_opening(0.0) == 0.0  # a thin rod: the fingers close fully


def test_the_slide_clearance_is_the_knights_closed_footprint() -> None:
    widest = max(chess.PIECE_TYPES, key=closed_footprint_radius)
    assert widest == chess.KNIGHT
    assert slide_clearance() == closed_footprint_radius(chess.KNIGHT)
    assert slide_clearance() == pytest.approx(0.0319, abs=0.05 * MM)
    assert hop.DEFAULT_CLEARANCE == slide_clearance()


def test_open_fingers_clear_an_adjacent_king_along_the_diagonal_not_along_the_rank() -> None:
    king_radius = config.PIECE_DIMENSIONS[chess.KING][1] / 2
    neighbour = np.array([config.SQUARE_SIZE, 0.0])
    assert open_finger_clearance(neighbour, king_radius) == pytest.approx(2.9 * MM, abs=0.1 * MM)
    assert open_finger_clearance(neighbour, king_radius, yaw=0.0) == pytest.approx(-8.5 * MM)


def test_the_pad_centre_is_half_a_pad_above_the_tip() -> None:
    assert gripper_shape.tip_z() - gripper_shape.pad_centre_z() == pytest.approx(
        motion_config.PAD_HALF_HEIGHT)
    names = [box.name for box in gripper_shape.finger_boxes()]
    assert names == ["upper", "pad_back", "pad_left", "pad_right"]
