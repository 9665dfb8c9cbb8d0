"""chesscog's crops cut from a BoardImageGeometry: sizes, windows, orientation, mirroring, and
the crop-window shift the real set's subset S needs."""

from __future__ import annotations

import math

import chess
import cv2
import numpy as np
import pytest

from twin import config
from twin.core import piece_square_protocol as protocol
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


# ------------------------------------------------------------------------------------------
# crops.py: the crop-window shift
# ------------------------------------------------------------------------------------------
def _random_top(side: int) -> np.ndarray:
    return np.random.default_rng(0).integers(0, 256, (side, side, 3), dtype=np.uint8)


def test_shift_px_rounds_quarter_squares_symmetrically():
    assert crops.shift_px((0.0, 0.0)) == (0, 0)
    assert [crops.shift_px(s) for s in protocol.QUARTER_SHIFTS] == [(0, -13), (0, 13), (-13, 0),
                                                                    (13, 0)]
    assert crops.shift_px((1.0, -0.5)) == (50, 25)
    with pytest.raises(ValueError):
        crops.shift_px((float("nan"), 0.0))


@pytest.mark.parametrize("square", [chess.E4, chess.A8, chess.H1, chess.B7])
@pytest.mark.parametrize("shift", protocol.QUARTER_SHIFTS)
def test_shifted_occupancy_crop_is_the_unshifted_crop_of_a_shifted_window(square, shift):
    top = _random_top(500)
    plain = crops.occupancy_crop(top, square)
    assert plain is not None and np.array_equal(plain, crops.occupancy_crop(top, square, (0, 0)))
    shifted = crops.occupancy_crop(top, square, shift)
    assert shifted.shape == plain.shape and not np.array_equal(shifted, plain)
    sx, sy = crops.shift_px(shift)
    # Move the picture the other way: its unshifted window then shows the shifted one.
    moved = np.roll(top, (-sy, -sx), axis=(0, 1))
    assert np.array_equal(shifted, crops.occupancy_crop(moved, square))
    # And it is the window of the square moved towards h (dx) and rank 8 (dy) in the top view.
    row, col = crops.square_row_col(square)
    y0, x0 = 25 + 50 * row + sy, 25 + 50 * col + sx
    assert np.array_equal(shifted, top[y0:y0 + 100, x0:x0 + 100])


@pytest.mark.parametrize("square", [chess.A8, chess.D4, chess.H1, chess.E5])
@pytest.mark.parametrize("shift", protocol.QUARTER_SHIFTS)
def test_shifted_piece_crop_is_the_unshifted_crop_of_a_shifted_window(square, shift):
    top = _random_top(800)
    plain = crops.piece_crop(top, square)
    shifted = crops.piece_crop(top, square, shift)
    assert shifted.shape == plain.shape == (200, 100, 3)
    assert not np.array_equal(shifted, plain)
    sx, sy = crops.shift_px(shift)
    moved = np.roll(top, (-sy, -sx), axis=(0, 1))
    assert np.array_equal(shifted, crops.piece_crop(moved, square))
    x1, y1, x2, y2 = crops.piece_window(square)
    assert crops.piece_window(square, shift) == (x1 + sx, y1 + sy, x2 + sx, y2 + sy)


def test_a_shift_towards_h_moves_the_window_right_before_mirroring():
    top = np.zeros((800, 800), np.uint8)
    x1, y1, x2, y2 = crops.piece_window(chess.B2)  # mirrored file
    top[y2 - 20, x2:x2 + 13] = 255  # just right of the window, in the board's frame
    assert crops.piece_crop(top, chess.B2).max() == 0
    crop = crops.piece_crop(top, chess.B2, (0.25, 0.0))
    assert crop[-20].max() == 255 and crop[-20, :13].min() == 255  # mirrored: at the left


def test_windows_leaving_the_top_view_are_black_there():
    top = np.full((500, 500, 3), 200, np.uint8)
    crop = crops.occupancy_crop(top, chess.A8, (-1.0, 1.0))  # 25 px out on both sides
    assert crop.shape == (100, 100, 3)
    assert crop[:25].max() == 0 and crop[:, :25].max() == 0 and crop[25:, 25:].min() == 200


def test_crops_of_an_image_take_one_shift_per_square():
    image = np.random.default_rng(1).integers(0, 256, (540, 960, 3), dtype=np.uint8)
    K = config.CameraIntrinsics(960, 540).matrix()
    geometry = project_board(config.BoardPose(), K, look_at_opencv(config.READY_CAMERA_POSITION,
                                                                    config.READY_CAMERA_TARGET))
    squares = [chess.A1, chess.E4]
    plain = crops.occupancy_crops(image, geometry, squares)
    assert np.array_equal(plain, crops.occupancy_crops(image, geometry, squares, [(0, 0)] * 2))
    shifted = crops.piece_crops(image, geometry, squares, [(0, 0), (0.25, 0)])
    assert np.array_equal(shifted[0], crops.piece_crops(image, geometry, [chess.A1])[0])
    assert not np.array_equal(shifted[1], crops.piece_crops(image, geometry, [chess.E4])[0])
    with pytest.raises(ValueError):
        crops.occupancy_crops(image, geometry, squares, [(0, 0)])


def test_batched_crops_are_the_crops_cut_one_by_one():
    image = np.random.default_rng(5).integers(0, 256, (540, 960, 3), dtype=np.uint8)
    K = config.CameraIntrinsics(960, 540).matrix()
    geometry = project_board(config.BoardPose(), K, look_at_opencv(config.READY_CAMERA_POSITION,
                                                                    config.READY_CAMERA_TARGET))
    squares = list(chess.SQUARES)
    shifts = [(0.0, 0.0), (0.25, -0.25), (-4.5, 5.0), (6.0, 0.5)] * 16  # some leave the view
    top = crops.piece_top_view(image, geometry)
    for sh in (None, shifts):
        one_by_one = []
        for sq, s in zip(squares, sh or [crops.NO_SHIFT] * 64):  # the window, mirrored, pasted
            x1, y1, x2, y2 = crops.piece_window(sq, s)
            cut = crops._cut(top, x1, y1, x2 - x1, y2 - y1)
            cut = cut[:, ::-1] if chess.square_file(sq) < 4 else cut
            canvas = np.zeros((200, 100, 3), np.uint8)
            canvas[200 - cut.shape[0]:, :cut.shape[1]] = cut
            one_by_one.append(canvas)
        batch = crops.cut_piece_crops(top, np.array(squares), sh)
        assert np.array_equal(batch, np.stack(one_by_one))
        assert np.array_equal(batch, crops.piece_crops(image, geometry, squares, sh))
        occ_top = crops.occupancy_top_view(image, geometry)
        assert np.array_equal(crops.occupancy_crops(image, geometry, squares, sh),
                              np.stack([crops.occupancy_crop(occ_top, sq, s) for sq, s in
                                        zip(squares, sh or [crops.NO_SHIFT] * 64)]))
    assert crops.cut_piece_crops(top, []).shape == (0, 200, 100, 3)
