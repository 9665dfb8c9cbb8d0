"""A synthetic hover view of the board for the localization tests: a top-view texture of the
table, board, squares and ArUco markers warped into a pinhole camera (no MuJoCo)."""

from __future__ import annotations

import math

import cv2
import numpy as np

from twin import board_geometry, config
from twin.core.transforms import look_at_opencv
from twin.perception import projection

INTRINSICS = config.CameraIntrinsics(width=1280, height=720)
K = INTRINSICS.matrix()
NOMINAL = config.BoardPose()
MOVED = config.BoardPose(
    x=NOMINAL.x + 0.02, y=NOMINAL.y - 0.015, yaw=math.radians(3.0), z=NOMINAL.z
)

# Synthetic top-view texture of the board on the table: 0.25 mm per texel, 0.6 m square.
TEXEL = 0.00025
HALF = 0.30
TEXELS = int(round(2 * HALF / TEXEL))
SUPERSAMPLE = 3


def hover_camera(pose: config.BoardPose = NOMINAL, dx: float = 0.0) -> np.ndarray:
    """Camera HOVER_CAMERA_HEIGHT above the nominal board centre, straight down, rank 8 up."""
    eye = [pose.x + dx, pose.y, pose.z + config.HOVER_CAMERA_HEIGHT]
    return look_at_opencv(eye, [pose.x + dx, pose.y, pose.z], up=(0.0, 1.0, 0.0))


def _texel(x: float, y: float) -> tuple[int, int]:
    """Board (x, y) -> (column, row) texel edge index (row 0 at +y)."""
    return int(round((x + HALF) / TEXEL)), int(round((HALF - y) / TEXEL))


def board_texture(skip: tuple[int, ...] = (), offsets: dict | None = None) -> np.ndarray:
    """Gray top view: table, white board border, checkered squares, the four markers."""
    offsets = offsets or {}
    tex = np.full((TEXELS, TEXELS), 110, np.uint8)
    b = config.BOARD_SIZE / 2
    c0, r0 = _texel(-b, b)
    c1, r1 = _texel(b, -b)
    tex[r0:r1, c0:c1] = 235
    grid = board_geometry.grid_points_board()
    for f in range(8):
        for r in range(8):
            if (f + r) % 2 == 0:  # a1 is dark
                ca, ra = _texel(*grid[f, r + 1])
                cb, rb = _texel(*grid[f + 1, r])
                tex[ra:rb, ca:cb] = 60
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.ARUCO_DICT))
    side = int(round(config.MARKER_SIZE / TEXEL))
    for mid, centre in board_geometry.marker_centres_board().items():
        if mid in skip:
            continue
        centre = centre + np.asarray(offsets.get(mid, (0.0, 0.0)))
        col, row = _texel(centre[0] - config.MARKER_SIZE / 2, centre[1] + config.MARKER_SIZE / 2)
        tex[row : row + side, col : col + side] = cv2.aruco.generateImageMarker(
            dictionary, mid, side, borderBits=1
        )
    return tex


_TEXTURE = board_texture()


def render(
    pose: config.BoardPose, T_world_cam: np.ndarray, texture: np.ndarray = _TEXTURE
) -> np.ndarray:
    """Warp the texture into the camera (supersampled, area-averaged), as RGB."""
    uv = np.array([[0, 0], [TEXELS - 1, 0], [TEXELS - 1, TEXELS - 1], [0, TEXELS - 1]], float)
    xy = np.column_stack([-HALF + (uv[:, 0] + 0.5) * TEXEL, HALF - (uv[:, 1] + 0.5) * TEXEL])
    px = projection.project_points(board_geometry.board_to_world(xy, pose), K, T_world_cam)
    px_big = px * SUPERSAMPLE + (SUPERSAMPLE - 1) / 2
    H = cv2.getPerspectiveTransform(uv.astype(np.float32), px_big.astype(np.float32))
    w, h = INTRINSICS.width, INTRINSICS.height
    big = cv2.warpPerspective(
        texture, H, (w * SUPERSAMPLE, h * SUPERSAMPLE), flags=cv2.INTER_LINEAR, borderValue=90
    )
    gray = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA)
    return np.repeat(gray[..., None], 3, axis=2)


def true_marker_centres(pose: config.BoardPose) -> dict[int, np.ndarray]:
    return {
        mid: board_geometry.board_to_world(c, pose)
        for mid, c in board_geometry.marker_centres_board().items()
    }
