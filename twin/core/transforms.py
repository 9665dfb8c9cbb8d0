"""Rotations and rigid transforms, in one place: quaternions, 4x4 poses, camera look-at frames.

Quaternions are MuJoCo's (w, x, y, z) (products of them: ``mujoco.mju_mulQuat`` where MuJoCo is
loaded, scipy's :class:`Rotation` elsewhere); rotations are 3x3 matrices whose columns are the rotated
frame's axes; a pose is a 4x4 homogeneous transform. Everything here is numpy (Euler angles and
rotation vectors go through scipy's :class:`~scipy.spatial.transform.Rotation`, re-exported as
:data:`Rotation`), so that the pure cores and the layers above share one set of conventions.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
    "Rotation", "quat_z", "quat_matrix", "make_transform", "invert_transform", "look_at_mujoco",
    "look_at_opencv", "wrap_angle", "wrap_angle_modulo", "unit",
]


def quat_z(yaw: float) -> np.ndarray:
    """Return the (w, x, y, z) quaternion of a rotation by ``yaw`` (rad) about the z axis."""
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def quat_matrix(quat: np.ndarray) -> np.ndarray:
    """Return the 3x3 rotation matrix of a MuJoCo (w, x, y, z) quaternion."""
    w, x, y, z = np.asarray(quat, dtype=float)
    return Rotation.from_quat([x, y, z, w]).as_matrix()


def make_transform(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """Return the 4x4 homogeneous transform of a rotation (3, 3) and a translation (3,)."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(rotation, dtype=float).reshape(3, 3)
    T[:3, 3] = np.asarray(translation, dtype=float).reshape(3)
    return T


def invert_transform(T: np.ndarray) -> np.ndarray:
    """Return the inverse of a 4x4 rigid transform."""
    R, t = T[:3, :3], T[:3, 3]
    return make_transform(R.T, -R.T @ t)


def look_at_mujoco(position: np.ndarray, target: np.ndarray,
                   up: np.ndarray = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Return the rotation of a MuJoCo camera frame (looks along -z, y up) aimed at a target.

    Looking straight down (``up`` parallel to the view), image right is kept along world +x.
    """
    forward = np.asarray(target, float) - np.asarray(position, float)
    forward /= np.linalg.norm(forward)
    right = np.cross(forward, np.asarray(up, dtype=float))
    if np.linalg.norm(right) < 1e-9:
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    upward = np.cross(right, forward)
    return np.column_stack([right, upward, -forward])


def look_at_opencv(eye: np.ndarray, target: np.ndarray,
                   up: np.ndarray = (0.0, 0.0, 1.0)) -> np.ndarray:
    """Return ``T_world_cam`` of an OpenCV camera (z forward, y down) at ``eye`` aimed at ``target``.

    Args:
        eye: Camera position (3,) in the world.
        target: Point (3,) the optical axis passes through.
        up: World direction that appears upwards in the image (must not be parallel to the
            viewing direction; for a camera looking straight down pass e.g. ``(0, 1, 0)`` to put
            the board's rank 8 at the top of the image).

    Raises:
        ValueError: If ``up`` is parallel to the viewing direction.
    """
    eye = np.asarray(eye, dtype=float)
    z = np.asarray(target, dtype=float) - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, np.asarray(up, dtype=float))
    norm = np.linalg.norm(x)
    if norm < 1e-9:
        raise ValueError("look_at: 'up' is parallel to the viewing direction")
    x /= norm
    y = np.cross(z, x)
    return make_transform(np.column_stack([x, y, z]), eye)


def wrap_angle(angle: float) -> float:
    """Return an angle (rad) wrapped into [-pi, pi]."""
    return math.atan2(math.sin(angle), math.cos(angle))


def wrap_angle_modulo(angle: float) -> float:
    """Return an angle (rad) wrapped into [-pi, pi) as ``(angle + pi) % 2 pi - pi``.

    Agrees with :func:`wrap_angle` up to the last bits (the sum with pi rounds small angles);
    kept because ``twin localize``'s reported yaw error has always been computed this way.
    """
    return (angle + math.pi) % (2 * math.pi) - math.pi


def unit(v: np.ndarray) -> np.ndarray:
    """Return ``v`` scaled to length 1 (the x axis for a zero vector)."""
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else np.array([1.0, 0.0, 0.0])
