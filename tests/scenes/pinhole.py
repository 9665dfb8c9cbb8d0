"""A plain pinhole projection for the scene tests, written apart from
:mod:`twin.perception.projection` so that the renders are checked against an independent model."""

from __future__ import annotations

import numpy as np


def project(points_world: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray) -> np.ndarray:
    """Project world points (N, 3) to pixels (N, 2) through K and the optical frame's pose."""
    T_cam_world = np.linalg.inv(T_world_cam)
    cam = points_world @ T_cam_world[:3, :3].T + T_cam_world[:3, 3]
    px = cam @ K.T
    return px[:, :2] / px[:, 2:3]
