"""chesscog's crops cut from a BoardImageGeometry: sizes, windows, orientation, mirroring."""

from __future__ import annotations

import math

import chess
import cv2
import numpy as np
import pytest

from twin import config
from twin.core.transforms import look_at_opencv
from twin.perception import crops
from twin.perception.projection import project_board

INTRINSICS = config.CameraIntrinsics(width=1280, height=720)
K = INTRINSICS.matrix()
POSE = config.BoardPose(x=0.01, y=0.40, yaw=math.radians(2.0))


def _ready_geometry():
    T = look_at_opencv(config.READY_CAMERA_POSITION, config.READY_CAMERA_TARGET)
    return project_board(POSE, K, T)


def _paint_square(image: np.ndarray, geometry, square: chess.Square, colour) -> None:
    quad = np.round(geometry.squares_px[square] * 16).astype(np.int32)
    cv2.fillConvexPoly(image, quad, colour, lineType=cv2.LINE_8, shift=4)


def test_sizes_match_chesscog():
    assert crops.OCCUPANCY_CROP_PX == 100
    assert crops.PIECE_CROP_SIZE == (100, 200)
    image = np.zeros((INTRINSICS.height, INTRINSICS.width, 3), np.uint8)
    geometry = _ready_geometry()
    assert crops.occupancy_top_view(image, geometry).shape == (500, 500, 3)
    assert crops.piece_top_view(image, geometry).shape == (800, 800, 3)
    assert crops.occupancy_crops(image, geometry).shape == (64, 100, 100, 3)
    assert crops.piece_crops(image, geometry, [chess.A1, chess.H8]).shape == (2, 200, 100, 3)


@pytest.mark.parametrize("square, window", [
    (chess.A8, (150, 50, 250, 250)),   # far row: 3 squares up; outer file: 1 square out
    (chess.H1, (550, 500, 650, 600)),  # near row: 1 square up, 1 out
    (chess.D4, (337, 307, 400, 450)),  # inner file: 0.25 out; 1 + 2 * 3/7 up
    (chess.E5, (400, 242, 462, 400)),
])
def test_piece_windows(square, window):
    assert crops.piece_window(square) == window


def test_occupancy_crop_centres_its_square():
    geometry = _ready_geometry()
    image = np.zeros((INTRINSICS.height, INTRINSICS.width, 3), np.uint8)
    _paint_square(image, geometry, chess.E4, (255, 255, 255))
    crop = crops.occupancy_crops(image, geometry, [chess.E4])[0]
    assert crop[35:65, 35:65].min() == 255          # the square fills the middle 50 x 50
    assert crop[:20].max() == 0 and crop[-20:].max() == 0  # its 25 px border is the neighbours
    other = crops.occupancy_crops(image, geometry, [chess.E5])[0]
    assert other[35:65, 35:65].max() == 0
    assert other[-20:, 35:65].min() == 255          # e4 lies below e5 in the top view


def test_piece_crop_sits_bottom_left_and_mirrors_files_a_to_d():
    geometry = _ready_geometry()
    image = np.zeros((INTRINSICS.height, INTRINSICS.width, 3), np.uint8)
    pairs = {chess.B2: chess.A2, chess.G2: chess.H2}  # square -> its outward neighbour
    for square, outward in pairs.items():
        _paint_square(image, geometry, square, (255, 255, 255))
        _paint_square(image, geometry, outward, (255, 0, 0))
    for square, crop in zip(pairs, crops.piece_crops(image, geometry, list(pairs))):
        x1, _, x2, _ = crops.piece_window(square)
        row = crop[-25]  # the bottom 50 rows are the square's own row of the board
        assert row[10:40].min() == 255, chess.square_name(square)  # the square at the left...
        assert np.all(row[60:80] == (255, 0, 0)), chess.square_name(square)  # ...then outward
        assert np.all(crop[:, x2 - x1:] == 0)  # pasted at the left, black beyond the window
        assert np.all(crop[-44:-6, 10:40] == 255)


def test_crops_follow_the_geometry_not_the_image_layout():
    """The same board seen by two cameras gives the same top view (up to resampling)."""
    board_img = np.zeros((800, 800, 3), np.uint8)
    for sq in chess.SQUARES:
        r, c = crops.square_row_col(sq)
        colour = (40 + 25 * c, 40 + 25 * r, 200 if (r + c) % 2 else 60)
        board_img[200 + 50 * r:250 + 50 * r, 200 + 50 * c:250 + 50 * c] = colour
    views = []
    for eye in ([0.0, 0.12, 0.50], [0.10, 0.15, 0.55]):
        geometry = project_board(POSE, K, look_at_opencv(eye, [POSE.x, POSE.y, POSE.z]))
        H = geometry.homography_to_top_view(crops.BOARD_PX, crops.PIECE_MARGIN_PX)
        image = cv2.warpPerspective(board_img, np.linalg.inv(H), (INTRINSICS.width, INTRINSICS.height))
        views.append(crops.occupancy_crops(image, geometry, [chess.C3, chess.F6]))
    assert np.abs(views[0].astype(int) - views[1].astype(int))[:, 30:70, 30:70].mean() < 3
