"""The hand-eye calibration error model (twin.perception.hand_eye)."""

from __future__ import annotations

import numpy as np
import pytest

from twin.core.transforms import look_at_opencv
from twin.perception.hand_eye import HandEyeError
from twin.perception.localize import inject_hand_eye_error

T = look_at_opencv([0.05, 0.4, 0.6], [0.0, 0.4, 0.0], up=(0.0, 1.0, 0.0))


def test_no_error_leaves_the_pose_as_it_is():
    error = HandEyeError()
    believed = error.apply(T)
    assert np.array_equal(believed, T) and believed is not T
    assert error.to_dict() == {"translation_mm": 0.0, "rotation_deg": 0.0,
                               "translation_vector_mm": [0.0, 0.0, 0.0],
                               "rotation_vector_deg": [0.0, 0.0, 0.0]}


def test_random_errors_have_the_asked_magnitudes_and_repeat_with_the_seed():
    a = HandEyeError.random(2.0, 0.5, np.random.default_rng(7))
    b = HandEyeError.random(2.0, 0.5, np.random.default_rng(7))
    c = HandEyeError.random(2.0, 0.5, np.random.default_rng(8))
    assert a == b and a != c
    assert a.translation_mm == pytest.approx(2.0) and a.angle_deg == pytest.approx(0.5)
    d = a.to_dict()
    assert np.linalg.norm(d["translation_vector_mm"]) == pytest.approx(2.0)
    assert d["rotation_deg"] == pytest.approx(0.5)


def test_apply_is_the_localizers_injection_in_the_optical_frame():
    error = HandEyeError(translation_m=(0.004, 0.0, 0.0), rotation_deg=(0.0, 0.3, 0.0))
    np.testing.assert_allclose(error.apply(T), inject_hand_eye_error(T, [0.004, 0, 0], [0, 0.3, 0]))
    moved = HandEyeError(translation_m=(0.004, 0.0, 0.0)).apply(T)
    np.testing.assert_allclose(moved[:3, 3] - T[:3, 3], 0.004 * T[:3, 0], atol=1e-12)
