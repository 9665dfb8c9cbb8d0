"""A stored sample with its labels drawn on it: corners, grid, piece outlines and letters."""

from __future__ import annotations

import chess
import cv2
import numpy as np

from twin import config
from twin.datagen.reader import StoredSample

_CORNER_NAMES = ("a1", "h1", "h8", "a8")


def _text(img: np.ndarray, text: str, centre, scale: float, colour, outline) -> None:
    font = cv2.FONT_HERSHEY_SIMPLEX
    thick = max(1, int(round(2 * scale)))
    (w, h), _ = cv2.getTextSize(text, font, scale, thick)
    org = (int(centre[0] - w / 2), int(centre[1] + h / 2))
    cv2.putText(img, text, org, font, scale, outline, thick + 2, cv2.LINE_AA)
    cv2.putText(img, text, org, font, scale, colour, thick, cv2.LINE_AA)


def draw_labels(sample: StoredSample) -> np.ndarray:
    """Return the sample's image (BGR) with its labels drawn.

    Green: the 9 x 9 grid; red dots: the playing-area corners, named; yellow: the outline of
    each piece's instance mask; each occupied square gets its FEN letter (white letters for
    White, black for Black) at its centre, with the piece's visibility when below 0.9.
    """
    img = sample.image(bgr=True)
    height, width = img.shape[:2]
    scale = max(width / config.CAMERA_WIDTH, 0.5)
    grid = np.asarray(sample.grid_px, dtype=float)
    lw = max(1, int(round(2 * scale)))
    for i in range(9):
        for line in (grid[i, :], grid[:, i]):
            cv2.polylines(img, [np.round(line * 16).astype(np.int32)], False, (0, 200, 0), lw,
                          cv2.LINE_AA, shift=4)
    labels = sample.label_map()
    edges = cv2.morphologyEx(((labels > 0) & (labels < 255)).astype(np.uint8) * labels,
                             cv2.MORPH_GRADIENT, np.ones((3, 3), np.uint8))
    img[edges > 0] = (0, 220, 255)
    for name, c in zip(_CORNER_NAMES, np.asarray(sample.corners_px)):
        cv2.circle(img, (int(round(c[0])), int(round(c[1]))), max(3, int(6 * scale)), (0, 0, 255),
                   -1, cv2.LINE_AA)
        _text(img, name, (c[0], c[1] - 22 * scale), 0.7 * scale, (0, 0, 255), (255, 255, 255))
    visibility = np.asarray(sample.visibility)
    for square, symbol in sample.piece_symbols().items():
        f, r = chess.square_file(square), chess.square_rank(square)
        centre = grid[f:f + 2, r:r + 2].reshape(-1, 2).mean(axis=0)
        white = symbol.isupper()
        _text(img, symbol, centre, 1.1 * scale, (255, 255, 255) if white else (0, 0, 0),
              (0, 0, 0) if white else (255, 255, 255))
        if visibility[square] < 0.9:
            _text(img, f"{visibility[square]:.2f}", centre + (0, 26 * scale), 0.5 * scale,
                  (0, 0, 255), (255, 255, 255))
    _text(img, f"#{sample.index} {sample.split} {sample.view}: {sample.fen}",
          (width / 2, 24 * scale), 0.7 * scale, (255, 255, 255), (0, 0, 0))
    return img
