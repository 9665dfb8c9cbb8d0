"""The board's texture: squares, border, coordinates and the four ArUco markers.

The markers are drawn with OpenCV's aruco module (the dictionary and ids of :mod:`twin.config`),
so OpenCV detects them in renders. The texture maps onto the top face of the board box with its
first row at the far edge (+y, rank 8) and its first column at the a-file edge (-x), which is how
MuJoCo lays a 2D texture on a box face seen from above.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from twin import board_geometry, config, images

#: Texture pixels per metre of board: 1920 px over 480 mm, so that every edge of the board, its
#: squares (200 px) and its markers (100 px) falls exactly on a texel edge. A marker drawn a
#: fraction of a texel too large looks closer to the camera and lifts the localized board.
DEFAULT_PX_PER_M = 4000.0


@dataclass(frozen=True)
class BoardColours:
    """RGB colours (0-255) of the board's printed surface.

    Attributes:
        light: Light squares.
        dark: Dark squares.
        border: The 40 mm frame around the playing area.
        marker_margin: The quiet zone printed around each marker (white for detection).
        text: File letters and rank numbers on the border.
    """

    light: tuple[int, int, int] = (226, 200, 158)
    dark: tuple[int, int, int] = (146, 94, 58)
    border: tuple[int, int, int] = (112, 70, 42)
    marker_margin: tuple[int, int, int] = (250, 250, 250)
    text: tuple[int, int, int] = (236, 220, 190)


def aruco_dictionary() -> cv2.aruco.Dictionary:
    """Return OpenCV's predefined dictionary named in :data:`twin.config.ARUCO_DICT`."""
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.ARUCO_DICT))


def _to_px(xy: np.ndarray, px_per_m: float) -> np.ndarray:
    """Board-frame (x, y) in metres to texture (column, row) in pixels (row 0 at +y)."""
    half = config.BOARD_SIZE / 2
    return np.stack([(xy[..., 0] + half) * px_per_m, (half - xy[..., 1]) * px_per_m], axis=-1)


def board_texture(
    px_per_m: float = DEFAULT_PX_PER_M,
    colours: BoardColours = BoardColours(),
    *,
    coordinates: bool = True,
    markers: bool = True,
) -> np.ndarray:
    """Draw the board's top face.

    Args:
        px_per_m: Resolution of the texture.
        colours: Colours of squares, border and markings.
        coordinates: Whether to print file letters and rank numbers on the border.
        markers: Whether to print the four ArUco markers (the robot's board has them; other
            boards, for the data generator's wide domain, may not).

    Returns:
        An (N, N, 3) uint8 RGB image, N = round(board size * px_per_m).
    """
    n = int(round(config.BOARD_SIZE * px_per_m))
    img = np.empty((n, n, 3), np.uint8)
    img[:] = colours.border
    half_sq = config.SQUARE_SIZE / 2
    for square, centre in enumerate(board_geometry.square_centres_board()):
        light = (square // 8 + square % 8) % 2 == 1  # a1 is dark
        (c0, r0), (c1, r1) = np.rint(
            _to_px(np.array([centre + [-half_sq, half_sq], centre + [half_sq, -half_sq]]), px_per_m)
        ).astype(int)
        img[r0:r1, c0:c1] = colours.light if light else colours.dark

    if coordinates:
        _draw_coordinates(img, px_per_m, colours.text)
    if not markers:
        return img

    dictionary = aruco_dictionary()
    margin = (config.BORDER - config.MARKER_SIZE) / 2 * 0.8
    for marker_id in config.MARKER_IDS.values():
        corners = board_geometry.marker_corners_board(marker_id)[:, :2]
        (c0, r0) = np.rint(_to_px(corners[0] + [-margin, margin], px_per_m)).astype(int)
        (c1, r1) = np.rint(_to_px(corners[2] + [margin, -margin], px_per_m)).astype(int)
        img[r0:r1, c0:c1] = colours.marker_margin
        (c0, r0) = np.rint(_to_px(corners[0], px_per_m)).astype(int)
        (c1, r1) = np.rint(_to_px(corners[2], px_per_m)).astype(int)
        marker = cv2.aruco.generateImageMarker(dictionary, marker_id, c1 - c0)
        img[r0:r1, c0:c1] = marker[: r1 - r0, : c1 - c0, None]
    return img


def _draw_coordinates(img: np.ndarray, px_per_m: float, colour: tuple[int, int, int]) -> None:
    """Print a-h below and above the files and 1-8 beside the ranks, in OpenCV's Hershey font."""
    scale = config.BORDER * px_per_m / 70
    thickness = max(1, int(round(scale * 2)))
    offset = config.PLAYING_AREA / 2 + config.BORDER / 2
    for i in range(8):
        along = (i - 3.5) * config.SQUARE_SIZE
        labels = [
            ("abcdefgh"[i], (along, -offset)),
            ("abcdefgh"[i], (along, offset)),
            (str(i + 1), (-offset, along)),
            (str(i + 1), (offset, along)),
        ]
        for text, xy in labels:
            (w, h), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, thickness)
            col, row = _to_px(np.array(xy), px_per_m)
            org = (int(col - w / 2), int(row + h / 2))
            cv2.putText(img, text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, colour, thickness,
                        cv2.LINE_AA)


def encode_png(rgb: np.ndarray) -> bytes:
    """Encode an RGB image as PNG bytes (for MjSpec's in-memory assets), at OpenCV's default
    compression (:func:`twin.images.encode_png`)."""
    return images.encode_png(images.rgb_to_bgr(rgb), compression=None)
