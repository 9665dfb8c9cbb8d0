"""The data set's storage format of images: JPEG or PNG photos, PNG label and depth maps.

Every encoding the shards hold, and the decoding the reader needs. PNGs are written with zlib
level 1 (:func:`twin.images.encode_png`): fast, for a few per cent more bytes.
"""

from __future__ import annotations

import cv2
import numpy as np

from twin.images import encode_png

#: Image encodings.
FORMATS = ("jpeg", "png")


def encode_image(bgr: np.ndarray, image_format: str, jpeg_quality: int) -> bytes:
    """Encode a BGR image as JPEG (at a quality) or PNG (fast, lossless)."""
    if image_format == "png":
        return encode_png(bgr, 1)
    if image_format != "jpeg":
        raise ValueError(f"unknown image format {image_format!r}: choose one of {FORMATS}")
    ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
    if not ok:
        raise RuntimeError(f"OpenCV could not encode the image as {image_format}")
    return buf.tobytes()


def encode_labels(labels: np.ndarray) -> bytes:
    """Encode a uint8 label map as PNG (run-length strategy: fast and small)."""
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(labels),
                           [cv2.IMWRITE_PNG_COMPRESSION, 1, cv2.IMWRITE_PNG_STRATEGY,
                            cv2.IMWRITE_PNG_STRATEGY_RLE])
    if not ok:
        raise RuntimeError("OpenCV could not encode the label map")
    return buf.tobytes()


def encode_depth(depth_m: np.ndarray) -> bytes:
    """Encode a depth map (m) as a 16-bit PNG in millimetres (0: nothing within 65 m)."""
    mm = np.clip(np.round(np.asarray(depth_m) * 1000.0), 0, 65535).astype(np.uint16)
    return encode_png(mm, 1)


def decode_image(blob: bytes | np.ndarray, flags: int = cv2.IMREAD_UNCHANGED) -> np.ndarray:
    """Decode an encoded image (JPEG / PNG bytes) with OpenCV."""
    buf = np.frombuffer(blob, np.uint8) if isinstance(blob, bytes) else np.asarray(blob, np.uint8)
    img = cv2.imdecode(buf, flags) if buf.size else None  # OpenCV raises on empty input
    if img is None:
        raise ValueError("cannot decode the stored image")
    return img
