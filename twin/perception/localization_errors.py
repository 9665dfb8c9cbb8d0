"""How far a localized board is from the true one: per-square errors and poses in mm, degrees.

:func:`square_errors` compares a fit (or any board pose) with the truth over the 64 square
centres and the 81 grid corners; :func:`pose_dict` writes a pose in the units reports use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from twin import board_geometry, config


@dataclass(frozen=True)
class SquareErrors:
    """Error of a fitted board against the true one, over the 64 square centres.

    Attributes:
        per_square_mm: (64,) distance in mm between each fitted and true square centre.
        xy_mm: (64,) the horizontal part of it.
        z_mm: Fitted minus true board height in mm (the same for every square).
        grid_max_mm: Largest distance in mm over the 81 grid corners.
    """

    per_square_mm: np.ndarray
    xy_mm: np.ndarray
    z_mm: float
    grid_max_mm: float

    @property
    def mean_mm(self) -> float:
        """Mean square-centre error in mm."""
        return float(self.per_square_mm.mean())

    @property
    def max_mm(self) -> float:
        """Largest square-centre error in mm."""
        return float(self.per_square_mm.max())

    def to_dict(self) -> dict[str, float]:
        """Return the summary figures (mm)."""
        return {
            "mean_mm": self.mean_mm,
            "max_mm": self.max_mm,
            "xy_mean_mm": float(self.xy_mm.mean()),
            "xy_max_mm": float(self.xy_mm.max()),
            "z_mm": self.z_mm,
            "grid_corner_max_mm": self.grid_max_mm,
        }


def square_errors(fit_or_pose, true_pose: config.BoardPose) -> SquareErrors:
    """Compare a fitted board (a BoardFit or a BoardPose) with the true pose, per square."""
    pose: config.BoardPose = getattr(fit_or_pose, "pose", fit_or_pose)
    centres = board_geometry.square_centres_board()
    fitted = board_geometry.board_to_world(centres, pose)
    truth = board_geometry.board_to_world(centres, true_pose)
    d = (fitted - truth) * 1e3
    grid = board_geometry.grid_points_board().reshape(-1, 2)
    grid_d = board_geometry.board_to_world(grid, pose) - board_geometry.board_to_world(
        grid, true_pose
    )
    return SquareErrors(
        per_square_mm=np.linalg.norm(d, axis=1),
        xy_mm=np.linalg.norm(d[:, :2], axis=1),
        z_mm=float((pose.z - true_pose.z) * 1e3),
        grid_max_mm=float(np.linalg.norm(grid_d, axis=1).max() * 1e3),
    )


def pose_dict(pose: config.BoardPose) -> dict[str, float]:
    """Return a board pose in mm and degrees."""
    return {
        "x_mm": pose.x * 1e3,
        "y_mm": pose.y * 1e3,
        "yaw_deg": math.degrees(pose.yaw),
        "z_mm": pose.z * 1e3,
    }
