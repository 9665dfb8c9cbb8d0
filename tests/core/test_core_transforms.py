"""Tests of twin.core.transforms: quaternions, 4x4 poses, look-at frames and angle wrapping.

(Named with its package: tests/train has a test of twin.train.transforms.)
"""

import math

import numpy as np
import pytest

from twin.core import transforms as tf


def _is_rotation(R):
    return np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(R), 1.0)


@pytest.mark.parametrize("yaw", [0.0, 0.3, -2.0, math.pi])
def test_quat_z_is_scipys_rotation_about_z_in_mujocos_order(yaw):
    q = tf.quat_z(yaw)
    x, y, z, w = tf.Rotation.from_euler("z", yaw).as_quat()
    assert np.allclose(q, [w, x, y, z]) or np.allclose(q, [-w, -x, -y, -z])
    assert np.linalg.norm(q) == pytest.approx(1.0)


def test_make_and_invert_transform_compose_to_the_identity():
    rng = np.random.default_rng(0)
    R = tf.Rotation.random(random_state=1).as_matrix()
    t = rng.normal(size=3)
    T = tf.make_transform(R, t)
    assert T.shape == (4, 4) and np.array_equal(T[3], [0, 0, 0, 1])
    np.testing.assert_allclose(T[:3, :3], R)
    np.testing.assert_allclose(T[:3, 3], t)
    np.testing.assert_allclose(tf.invert_transform(T) @ T, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(tf.invert_transform(T), np.linalg.inv(T), atol=1e-12)


def test_look_at_mujoco_looks_along_minus_z_at_the_target():
    eye, target = np.array([0.3, -0.2, 1.0]), np.array([0.0, 0.4, 0.0])
    R = tf.look_at_mujoco(eye, target)
    assert _is_rotation(R)
    forward = (target - eye) / np.linalg.norm(target - eye)
    np.testing.assert_allclose(-R[:, 2], forward, atol=1e-12)
    assert R[2, 1] > 0  # image up has a world-up component
    down = tf.look_at_mujoco(np.array([0.0, 0.0, 1.0]), np.zeros(3))
    np.testing.assert_allclose(down[:, 0], [1.0, 0.0, 0.0])  # straight down: right is +x


def test_look_at_opencv_puts_the_target_on_the_optical_axis():
    eye, target = np.array([0.1, 0.0, 0.6]), np.array([0.0, 0.4, 0.0])
    T = tf.look_at_opencv(eye, target)
    assert _is_rotation(T[:3, :3])
    cam = tf.invert_transform(T) @ np.append(target, 1.0)
    assert cam[0] == pytest.approx(0.0, abs=1e-12) and cam[1] == pytest.approx(0.0, abs=1e-12)
    assert cam[2] == pytest.approx(np.linalg.norm(target - eye))
    above = np.append(target + [0.0, 0.0, 0.1], 1.0)  # world up appears up: image y < 0
    assert (tf.invert_transform(T) @ above)[1] < 0
    with pytest.raises(ValueError, match="parallel"):
        tf.look_at_opencv(np.array([0.0, 0.0, 1.0]), np.zeros(3))


def test_the_two_wraps_agree_and_stay_in_range():
    for angle in np.linspace(-20, 20, 401):
        a, b = tf.wrap_angle(angle), tf.wrap_angle_modulo(angle)
        assert -math.pi <= a <= math.pi and -math.pi <= b < math.pi
        assert math.isclose(math.cos(a), math.cos(angle), abs_tol=1e-9)
        assert math.isclose(math.sin(a), math.sin(angle), abs_tol=1e-9)
        if abs(abs(a) - math.pi) > 1e-9:
            assert a == pytest.approx(b, abs=1e-12)


def test_unit_normalizes_and_gives_x_for_zero():
    np.testing.assert_allclose(tf.unit(np.array([3.0, 4.0, 0.0])), [0.6, 0.8, 0.0])
    np.testing.assert_array_equal(tf.unit(np.zeros(3)), [1.0, 0.0, 0.0])
