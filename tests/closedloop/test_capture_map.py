"""Tests of twin.closedloop.capture_map: the interpolated capture range."""

from __future__ import annotations

import numpy as np
import pytest

from twin.closedloop.capture_map import CaptureMap


def test_the_map_interpolates_inside_and_is_zero_outside() -> None:
    axis = np.array([-0.003, 0.0, 0.003])
    success = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 0.0]])
    cmap = CaptureMap("pawn", axis, success)
    assert cmap(np.array([0.0, 0.0])) == pytest.approx(1.0)
    assert cmap(np.array([0.0015, 0.0])) == pytest.approx(1.0)
    assert cmap(np.array([-0.0015, 0.0])) == pytest.approx(0.5)
    assert cmap(np.array([0.0, 0.0015])) == pytest.approx(0.5)
    assert cmap(np.array([[0.01, 0.0], [0.0, -0.004]])).tolist() == [0.0, 0.0]
    back = CaptureMap.from_dict(cmap.to_dict())
    assert np.allclose(back.axis, axis) and np.array_equal(back.success, success)


def test_a_set_down_adds_the_offset_the_grasp_left() -> None:
    axis = np.array([-0.003, 0.0, 0.003])
    carried = np.ones((3, 3))
    landing = np.zeros((3, 3, 2))
    landing[:, 2] = (0.004, 0.0)  # fingers 3 mm to +x leave the piece 4 mm off in the fingers
    cmap = CaptureMap("pawn", axis, carried.copy(), carried, landing)
    aim = np.array([[0.007, 0.0], [0.007, 0.0], [0.012, 0.0]])
    offsets = np.array([[0.0, 0.0], [0.003, 0.0], [0.0, 0.0]])
    # aimed 7 mm off: within 10 mm alone, 11 mm off with the grasp's own 4 mm; 12 mm never
    assert cmap.placed_success(offsets, aim, 0.01).tolist() == [1.0, 0.0, 0.0]
    back = CaptureMap.from_dict(cmap.to_dict())
    assert np.allclose(back.landing, landing) and np.array_equal(back.carried, carried)
    # a map measured without landings keeps the old rule: the aim alone
    assert CaptureMap("pawn", axis, carried).placed_success(offsets, aim, 0.01).tolist() == \
        [1.0, 1.0, 0.0]


def test_a_scaled_map_takes_the_piece_over_a_scaled_range() -> None:
    axis = np.array([-0.003, 0.0, 0.003])
    success = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 1.0], [0.0, 0.0, 0.0]])
    landing = np.zeros((3, 3, 2))
    landing[1, 2] = (0.002, 0.0)
    cmap = CaptureMap("king", axis, success, success.copy(), landing)
    half = cmap.scaled(0.5)
    assert half(np.array([0.0015, 0.0])) == pytest.approx(1.0)
    assert half(np.array([0.003, 0.0])) == 0.0  # outside the halved grid
    # the landing shrinks with the range: 1 mm at the edge of the halved range, not 2 mm
    assert half.placed_success(np.array([0.0015, 0.0]), np.array([0.0085, 0.0]), 0.01) == 1.0
    assert cmap.placed_success(np.array([0.003, 0.0]), np.array([0.0085, 0.0]), 0.01) == 0.0
    assert CaptureMap.from_dict(half.to_dict())(np.array([0.0015, 0.0])) == pytest.approx(1.0)
    narrow_y = cmap.scaled(1.0, 0.5)
    assert narrow_y(np.array([0.003, 0.0])) == pytest.approx(1.0)
    assert narrow_y(np.array([0.0, 0.0015])) == pytest.approx(0.0, abs=1e-6)
