"""Geometry of the board: squares, grid points and markers, in the board frame and the world.

Pure functions of the numbers in :mod:`twin.config`; no MuJoCo. The board frame has its origin
at the centre of the playing area on the board's top surface, +x towards the h-file and +y
towards rank 8 (see :mod:`twin.config`). Every other part of the package (the scene, data
labels, localization, crops, motion) takes its square geometry from here.
"""

from __future__ import annotations

import chess
import numpy as np

from twin import config


def square_centre_board(square: chess.Square) -> np.ndarray:
    """Return the (x, y) centre of a square in the board frame, in metres.

    Args:
        square: A python-chess square index (0 = a1, 63 = h8).
    """
    file, rank = chess.square_file(square), chess.square_rank(square)
    return np.array([(file - 3.5) * config.SQUARE_SIZE, (rank - 3.5) * config.SQUARE_SIZE])


def square_centres_board() -> np.ndarray:
    """Return the (64, 2) square centres in the board frame, indexed by python-chess square."""
    return np.stack([square_centre_board(sq) for sq in chess.SQUARES])


def grid_points_board() -> np.ndarray:
    """Return the (9, 9, 2) grid intersections: ``[i, j]`` is file line i, rank line j.

    ``[0, 0]`` is the outer corner of a1, ``[8, 8]`` the outer corner of h8.
    """
    lines = (np.arange(9) - 4.0) * config.SQUARE_SIZE
    gx, gy = np.meshgrid(lines, lines, indexing="ij")
    return np.stack([gx, gy], axis=-1)


def playing_area_corners_board() -> np.ndarray:
    """Return the (4, 2) outer corners of the playing area: a1, h1, h8, a8 (counter-clockwise)."""
    grid = grid_points_board()
    return np.stack([grid[0, 0], grid[8, 0], grid[8, 8], grid[0, 8]])


def marker_centres_board() -> dict[int, np.ndarray]:
    """Return each ArUco marker id's (x, y) centre in the board frame.

    Each marker sits in the border patch at its corner of the board (SPEC: id 1 at a1, 2 at h1,
    3 at h8, 4 at a8).
    """
    half = config.BOARD_SIZE / 2 - config.MARKER_CENTRE_FROM_EDGE
    signs = {"a1": (-1, -1), "h1": (1, -1), "h8": (1, 1), "a8": (-1, 1)}
    return {
        marker_id: np.array([signs[corner][0] * half, signs[corner][1] * half])
        for corner, marker_id in config.MARKER_IDS.items()
    }


def marker_corners_board(marker_id: int) -> np.ndarray:
    """Return the (4, 3) corners of one marker in the board frame, in OpenCV's aruco order.

    Markers are printed with their image's top edge towards rank 8 (+y), so OpenCV's order
    (top-left, top-right, bottom-right, bottom-left) maps to (-x+y, +x+y, +x-y, -x-y).
    """
    centre = marker_centres_board()[marker_id]
    h = config.MARKER_SIZE / 2
    offsets = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
    xy = centre + offsets
    return np.column_stack([xy, np.zeros(4)])


def board_rotation(yaw: float) -> np.ndarray:
    """Return the 3x3 rotation of the board frame in the world for a yaw in radians."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def board_to_world(points: np.ndarray, pose: config.BoardPose) -> np.ndarray:
    """Map board-frame points to the world frame.

    Args:
        points: Array of shape (..., 2) (on the surface, z = 0) or (..., 3).
        pose: The board's pose in the world.

    Returns:
        Array of shape (..., 3) in the world frame.
    """
    pts = np.asarray(points, dtype=float)
    if pts.shape[-1] == 2:
        pts = np.concatenate([pts, np.zeros(pts.shape[:-1] + (1,))], axis=-1)
    return pts @ board_rotation(pose.yaw).T + np.array([pose.x, pose.y, pose.z])


def world_to_board(points: np.ndarray, pose: config.BoardPose) -> np.ndarray:
    """Map world-frame points of shape (..., 3) to the board frame (inverse of board_to_world)."""
    pts = np.asarray(points, dtype=float) - np.array([pose.x, pose.y, pose.z])
    return pts @ board_rotation(pose.yaw)


def square_centre_world(square: chess.Square, pose: config.BoardPose) -> np.ndarray:
    """Return the (x, y, z) world position of a square's centre on the board surface."""
    return board_to_world(square_centre_board(square), pose)


def square_at_board(xy: np.ndarray) -> chess.Square | None:
    """Return the square containing a board-frame (x, y) point, or None if off the playing area."""
    file = int(np.floor(xy[0] / config.SQUARE_SIZE + 4))
    rank = int(np.floor(xy[1] / config.SQUARE_SIZE + 4))
    if 0 <= file < 8 and 0 <= rank < 8:
        return chess.square(file, rank)
    return None
