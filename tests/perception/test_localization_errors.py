"""Localization error figures (twin.perception.localization_errors): per square, mm, degrees."""

from __future__ import annotations

import math

import numpy as np
import pytest

from twin import config
from twin.perception.localization_errors import pose_dict, square_errors

TRUE = config.BoardPose(x=0.01, y=0.40, yaw=math.radians(1.0), z=0.015)


def test_the_truth_has_no_error():
    err = square_errors(TRUE, TRUE)
    assert err.max_mm == 0.0 and err.z_mm == 0.0 and err.grid_max_mm == 0.0


def test_a_shift_is_the_same_error_on_every_square():
    moved = config.BoardPose(x=TRUE.x + 0.003, y=TRUE.y - 0.004, yaw=TRUE.yaw, z=TRUE.z + 0.001)
    err = square_errors(moved, TRUE)
    np.testing.assert_allclose(err.xy_mm, 5.0)  # a 3-4-5 triangle
    np.testing.assert_allclose(err.per_square_mm, math.sqrt(26.0))
    assert err.z_mm == pytest.approx(1.0)
    d = err.to_dict()
    assert d["xy_mean_mm"] == pytest.approx(5.0) and d["mean_mm"] == pytest.approx(math.sqrt(26))
    assert set(d) == {"mean_mm", "max_mm", "xy_mean_mm", "xy_max_mm", "z_mm",
                      "grid_corner_max_mm"}


def test_a_turn_grows_towards_the_corners():
    turned = config.BoardPose(x=TRUE.x, y=TRUE.y, yaw=TRUE.yaw + math.radians(0.5), z=TRUE.z)
    err = square_errors(turned, TRUE)
    # The outermost square centres lie 3.5 squares from the centre on both axes; the grid's
    # corners 4 squares: each moves along the chord 2 r sin(angle / 2).
    radius = math.hypot(3.5, 3.5) * config.SQUARE_SIZE
    assert err.max_mm == pytest.approx(2 * radius * math.sin(math.radians(0.25)) * 1e3, rel=1e-6)
    assert err.grid_max_mm == pytest.approx(err.max_mm * 4 / 3.5, rel=1e-6)
    assert err.per_square_mm.min() < err.max_mm / 5


def test_a_fit_like_object_is_read_by_its_pose():
    class Fit:
        pose = config.BoardPose(x=TRUE.x + 0.001, y=TRUE.y, yaw=TRUE.yaw, z=TRUE.z)

    assert square_errors(Fit(), TRUE).max_mm == pytest.approx(1.0)


def test_pose_dict_is_in_mm_and_degrees():
    assert pose_dict(TRUE) == pytest.approx({"x_mm": 10.0, "y_mm": 400.0, "yaw_deg": 1.0,
                                             "z_mm": 15.0})
