"""Per-square crops for the occupancy and piece classifiers, in chesscog's geometry.

The board is first warped to a top view seen from White's side (a8 top left) with
:meth:`twin.perception.projection.BoardImageGeometry.homography_to_top_view`, squares
:data:`SQUARE_PX` = 50 px wide, as in chesscog (Wölflein & Arandjelović 2021):

* occupancy: a top view with a one-square margin (500 x 500 px); each crop is the square plus
  25 px on every side, 100 x 100 px;
* piece: a top view with a four-square margin (800 x 800 px); each crop extends upward by 1 to 3
  squares (more for rows far from the camera, whose pieces lean further into the image) and
  outward by 0.25 to 1 square (more for the outer files), is mirrored on files a-d so that every
  crop sees its piece from the same side, and is pasted at the bottom left of a 100 x 200 px
  (W x H) canvas.

Training data (:mod:`twin.datagen`) and recognition at run time cut their crops with these
functions, from a :class:`~twin.perception.projection.BoardImageGeometry`, so both see the same
pixels for the same board.

Every crop function takes an optional crop-window ``shift = (dx, dy)`` in squares, in the board
frame: ``dx`` towards the h-file, ``dy`` towards rank 8 (up in the top view), as the shifted
subset S of the real piece-square set needs (:mod:`twin.core.piece_square_protocol`). The
window moves by whole top-view pixels, :func:`shift_px` (a quarter square is 13 px, rounded half
away from zero so that the four quarter shifts are equally long); the part of a window that
leaves the top view is black, like the top view's own outside. The default ``(0, 0)`` cuts
exactly the unshifted crops.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import chess
import numpy as np

from twin.perception.projection import BoardImageGeometry

#: Side of one square in the top views (px), chesscog's.
SQUARE_PX = 50
#: Side of the playing area in the top views (px).
BOARD_PX = 8 * SQUARE_PX
#: Margin around the playing area in the occupancy top view (px): one square.
OCCUPANCY_MARGIN_PX = SQUARE_PX
#: Margin around the playing area in the piece top view (px): (800 - 400) / 2, chesscog's.
PIECE_MARGIN_PX = 4 * SQUARE_PX
#: Occupancy crop side (px): the square plus half a square on each side.
OCCUPANCY_CROP_PX = 2 * SQUARE_PX
#: Piece crops: how far the window extends upward and outward, in squares (chesscog's).
PIECE_HEIGHT_INCREASE = (1.0, 3.0)
PIECE_WIDTH_INCREASE = (0.25, 1.0)
#: Piece crop canvas (W, H) in px: 100 x 200.
PIECE_CROP_SIZE = (int((1 + PIECE_WIDTH_INCREASE[1]) * SQUARE_PX),
                   int((1 + PIECE_HEIGHT_INCREASE[1]) * SQUARE_PX))
#: No crop-window shift.
NO_SHIFT = (0.0, 0.0)

Shift = tuple[float, float]


def _round_half_away(value: float) -> int:
    return int(math.copysign(math.floor(abs(value) + 0.5), value))


def shift_px(shift: Shift = NO_SHIFT) -> tuple[int, int]:
    """Return the (x, y) top-view pixel offset of a crop-window shift (dx, dy) in squares.

    ``dx`` (towards the h-file) moves the window right, ``dy`` (towards rank 8) moves it up,
    i.e. to smaller y; each is rounded half away from zero to whole pixels.
    """
    dx, dy = (float(v) for v in shift)
    if not (math.isfinite(dx) and math.isfinite(dy)):
        raise ValueError(f"crop-window shift must be finite, got {shift!r}")
    return _round_half_away(dx * SQUARE_PX), -_round_half_away(dy * SQUARE_PX)


def _cut(top_view: np.ndarray, x0: int, y0: int, width: int, height: int) -> np.ndarray:
    """Return ``top_view[y0:y0 + height, x0:x0 + width]``, black where it leaves the image."""
    h, w = top_view.shape[:2]
    if x0 >= 0 and y0 >= 0 and x0 + width <= w and y0 + height <= h:
        return top_view[y0:y0 + height, x0:x0 + width]
    out = np.zeros((height, width) + top_view.shape[2:], dtype=top_view.dtype)
    xa, ya = max(x0, 0), max(y0, 0)
    xb, yb = min(x0 + width, w), min(y0 + height, h)
    if xa < xb and ya < yb:
        out[ya - y0:yb - y0, xa - x0:xb - x0] = top_view[ya:yb, xa:xb]
    return out


def square_row_col(square: chess.Square) -> tuple[int, int]:
    """Return the (row, column) of a square in the top view: row 0 is rank 8, column 0 file a."""
    return 7 - chess.square_rank(square), chess.square_file(square)


def occupancy_top_view(image: np.ndarray, geometry: BoardImageGeometry) -> np.ndarray:
    """Warp an image to the occupancy top view (500 x 500 px, a8 top left).

    Args:
        image: The camera image (H, W) or (H, W, C).
        geometry: The board as this image sees it (:func:`twin.perception.projection.project_board`).
    """
    return geometry.warp_to_top_view(image, BOARD_PX, OCCUPANCY_MARGIN_PX)


def piece_top_view(image: np.ndarray, geometry: BoardImageGeometry) -> np.ndarray:
    """Warp an image to the piece top view (800 x 800 px, a8 top left)."""
    return geometry.warp_to_top_view(image, BOARD_PX, PIECE_MARGIN_PX)


def occupancy_crop(top_view: np.ndarray, square: chess.Square,
                   shift: Shift = NO_SHIFT) -> np.ndarray:
    """Cut one square's 100 x 100 px occupancy crop from the occupancy top view.

    Args:
        top_view: The occupancy top view (:func:`occupancy_top_view`).
        square: The square.
        shift: Crop-window shift (dx, dy) in squares (see the module docstring).
    """
    row, col = square_row_col(square)
    sx, sy = shift_px(shift)
    y0 = int(SQUARE_PX * (row + 0.5)) + sy
    x0 = int(SQUARE_PX * (col + 0.5)) + sx
    return _cut(top_view, x0, y0, OCCUPANCY_CROP_PX, OCCUPANCY_CROP_PX)


def piece_window(square: chess.Square, shift: Shift = NO_SHIFT) -> tuple[int, int, int, int]:
    """Return the (x1, y1, x2, y2) window of a square's piece crop in the piece top view.

    With a ``shift`` (squares, see the module docstring) the window moves by :func:`shift_px`;
    its size does not change.
    """
    row, col = square_row_col(square)
    (h_lo, h_hi), (w_lo, w_hi) = PIECE_HEIGHT_INCREASE, PIECE_WIDTH_INCREASE
    up = h_lo + (h_hi - h_lo) * (7 - row) / 7
    left = 0.0 if col >= 4 else w_lo + (w_hi - w_lo) * (3 - col) / 3
    right = 0.0 if col < 4 else w_lo + (w_hi - w_lo) * (col - 4) / 3
    m = PIECE_MARGIN_PX
    x1 = int(m + SQUARE_PX * (col - left))
    x2 = int(m + SQUARE_PX * (col + 1 + right))
    y1 = int(m + SQUARE_PX * (row - up))
    y2 = int(m + SQUARE_PX * (row + 1))
    sx, sy = shift_px(shift)
    return x1 + sx, y1 + sy, x2 + sx, y2 + sy


def piece_crop(top_view: np.ndarray, square: chess.Square, shift: Shift = NO_SHIFT) -> np.ndarray:
    """Cut one square's 100 x 200 px (W x H) piece crop from the piece top view.

    The window (shifted by ``shift``, squares in the board frame, before mirroring) is mirrored
    on files a-d and pasted at the bottom left of a black canvas.
    """
    width, height = PIECE_CROP_SIZE
    out = np.zeros((height, width) + top_view.shape[2:], dtype=top_view.dtype)
    _paste_piece_window(out, top_view, square, shift)
    return out


def _paste_piece_window(canvas: np.ndarray, top_view: np.ndarray, square: chess.Square,
                        shift: Shift) -> None:
    """Paste a square's piece window, mirrored on files a-d, at the bottom left of a black canvas."""
    x1, y1, x2, y2 = piece_window(square, shift)
    crop = _cut(top_view, x1, y1, x2 - x1, y2 - y1)
    if chess.square_file(square) < 4:
        crop = crop[:, ::-1]
    canvas[canvas.shape[0] - crop.shape[0]:, :crop.shape[1]] = crop


def _with_shifts(squares: Iterable[chess.Square],
                 shifts: Sequence[Shift] | None) -> list[tuple[chess.Square, Shift]]:
    squares = list(squares)
    if shifts is None:
        return [(sq, NO_SHIFT) for sq in squares]
    shifts = list(shifts)
    if len(shifts) != len(squares):
        raise ValueError(f"one shift per square: {len(squares)} squares, {len(shifts)} shifts")
    return list(zip(squares, shifts))


def occupancy_crops(image: np.ndarray, geometry: BoardImageGeometry,
                    squares: Iterable[chess.Square] = chess.SQUARES,
                    shifts: Sequence[Shift] | None = None) -> np.ndarray:
    """Return the occupancy crops (N, 100, 100, C) of the given squares of an image.

    ``shifts``, if given, holds one crop-window shift (dx, dy) per square (squares, see the
    module docstring); the image is warped once.
    """
    top = occupancy_top_view(image, geometry)
    pairs = _with_shifts(squares, shifts)
    out = np.empty((len(pairs), OCCUPANCY_CROP_PX, OCCUPANCY_CROP_PX) + top.shape[2:], top.dtype)
    for i, (sq, sh) in enumerate(pairs):
        out[i] = occupancy_crop(top, sq, sh)
    return out


def piece_crops(image: np.ndarray, geometry: BoardImageGeometry,
                squares: Iterable[chess.Square] = chess.SQUARES,
                shifts: Sequence[Shift] | None = None) -> np.ndarray:
    """Return the piece crops (N, 200, 100, C) of the given squares of an image.

    ``shifts``: one crop-window shift per square, as in :func:`occupancy_crops`.
    """
    return cut_piece_crops(piece_top_view(image, geometry), squares, shifts)


def cut_piece_crops(top_view: np.ndarray, squares: Iterable[chess.Square] = chess.SQUARES,
                    shifts: Sequence[Shift] | None = None) -> np.ndarray:
    """Return the piece crops (N, 200, 100, C) of the given squares, cut from the piece top view
    (:func:`piece_top_view`): :func:`piece_crops` without the warp, for cutting the crops of
    one image in more than one batch.
    """
    pairs = _with_shifts((int(sq) for sq in squares), shifts)
    width, height = PIECE_CROP_SIZE
    out = np.zeros((len(pairs), height, width) + top_view.shape[2:], top_view.dtype)
    for i, (sq, sh) in enumerate(pairs):  # pasted straight into the batch: no copy per crop
        _paste_piece_window(out[i], top_view, sq, sh)
    return out

