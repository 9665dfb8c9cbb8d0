"""The data set's image encodings: PNG through twin.images (same bytes), JPEG, labels, depth."""

from __future__ import annotations

import numpy as np
import pytest

from twin.datagen.codec import decode_image, encode_depth, encode_image, encode_labels
from twin.images import encode_png


def test_encodings_round_trip():
    rng = np.random.default_rng(0)
    bgr = rng.integers(0, 256, size=(36, 64, 3), dtype=np.uint8)
    png = encode_image(bgr, "png", 90)
    assert png == encode_png(bgr, 1)
    assert np.array_equal(decode_image(png), bgr)
    jpeg = decode_image(encode_image(bgr, "jpeg", 95))
    assert jpeg.shape == bgr.shape
    labels = rng.integers(0, 65, size=(36, 64), dtype=np.uint8)
    assert np.array_equal(decode_image(encode_labels(labels)), labels)
    depth = decode_image(encode_depth(np.full((4, 5), 1.2345)))
    assert depth.dtype == np.uint16 and np.all(depth == 1234)
    with pytest.raises(ValueError):
        encode_image(bgr, "gif", 90)
    with pytest.raises(ValueError):
        decode_image(b"not an image")
