"""Image encoding and decoding, in one place (OpenCV, imported when first used).

Images in the package are uint8 arrays, RGB where they come from the renderer and BGR where
OpenCV reads or writes them; the functions say which they take. PNGs are written with zlib
level 1 by default (the data sets' format; ``compression=None`` gives OpenCV's own default).
"""

from __future__ import annotations

import numpy as np

#: zlib level of the PNGs the package writes unless told otherwise.
PNG_COMPRESSION = 1


def encode_png(bgr: np.ndarray, compression: int | None = PNG_COMPRESSION) -> bytes:
    """Encode a BGR (or single-channel) image as PNG bytes.

    Args:
        bgr: The image.
        compression: zlib level 0-9, or None for OpenCV's default.

    Raises:
        ValueError: If OpenCV cannot encode the image.
    """
    import cv2

    params = [] if compression is None else [cv2.IMWRITE_PNG_COMPRESSION, int(compression)]
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(bgr), params)
    if not ok:
        raise ValueError("OpenCV could not encode the image as PNG")
    return buf.tobytes()


def rgb_to_bgr(rgb: np.ndarray) -> np.ndarray:
    """Return an RGB image with its channels in OpenCV's BGR order (and back)."""
    return np.ascontiguousarray(np.asarray(rgb)[..., ::-1])
