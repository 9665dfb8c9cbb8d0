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
