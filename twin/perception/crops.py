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
"""

from __future__ import annotations

from collections.abc import Iterable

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


def occupancy_crop(top_view: np.ndarray, square: chess.Square) -> np.ndarray:
    """Cut one square's 100 x 100 px occupancy crop from the occupancy top view."""
    row, col = square_row_col(square)
    y0 = int(SQUARE_PX * (row + 0.5))
    x0 = int(SQUARE_PX * (col + 0.5))
    return top_view[y0:y0 + OCCUPANCY_CROP_PX, x0:x0 + OCCUPANCY_CROP_PX]


def piece_window(square: chess.Square) -> tuple[int, int, int, int]:
    """Return the (x1, y1, x2, y2) window of a square's piece crop in the piece top view."""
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
    return x1, y1, x2, y2


def piece_crop(top_view: np.ndarray, square: chess.Square) -> np.ndarray:
    """Cut one square's 100 x 200 px (W x H) piece crop from the piece top view.

    The window is mirrored on files a-d and pasted at the bottom left of a black canvas.
    """
    x1, y1, x2, y2 = piece_window(square)
    crop = top_view[y1:y2, x1:x2]
    if chess.square_file(square) < 4:
        crop = crop[:, ::-1]
    width, height = PIECE_CROP_SIZE
    out = np.zeros((height, width) + top_view.shape[2:], dtype=top_view.dtype)
    out[height - crop.shape[0]:, :crop.shape[1]] = crop
    return out


def occupancy_crops(image: np.ndarray, geometry: BoardImageGeometry,
                    squares: Iterable[chess.Square] = chess.SQUARES) -> np.ndarray:
    """Return the occupancy crops (N, 100, 100, C) of the given squares of an image."""
    top = occupancy_top_view(image, geometry)
    return np.stack([occupancy_crop(top, sq) for sq in squares])


def piece_crops(image: np.ndarray, geometry: BoardImageGeometry,
                squares: Iterable[chess.Square] = chess.SQUARES) -> np.ndarray:
    """Return the piece crops (N, 200, 100, C) of the given squares of an image."""
    top = piece_top_view(image, geometry)
    return np.stack([piece_crop(top, sq) for sq in squares])

