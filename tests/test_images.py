"""Tests of twin.images: the one PNG encoder and the RGB/BGR swap."""

import cv2
import numpy as np
import pytest

from twin import images


def _image(seed=0, shape=(24, 32, 3)):
    return np.random.default_rng(seed).integers(0, 256, size=shape, dtype=np.uint8)


def test_encode_png_round_trips_colour_and_grey():
    bgr = _image()
    data = images.encode_png(bgr)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    np.testing.assert_array_equal(cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR), bgr)
    grey = _image(1, (8, 8))
    back = cv2.imdecode(np.frombuffer(images.encode_png(grey), np.uint8), cv2.IMREAD_UNCHANGED)
    np.testing.assert_array_equal(back, grey)


def test_the_compression_level_changes_the_bytes_not_the_pixels():
    smooth = np.tile(np.arange(256, dtype=np.uint8), (64, 1))[..., None].repeat(3, axis=2)
    fast, best, default = (images.encode_png(smooth, c) for c in (1, 9, None))
    assert images.PNG_COMPRESSION == 1 and images.encode_png(smooth) == fast
    assert len(best) <= len(fast)
    for data in (fast, best, default):
        np.testing.assert_array_equal(cv2.imdecode(np.frombuffer(data, np.uint8), 1), smooth)


def test_a_non_contiguous_view_is_encoded_as_its_pixels():
    bgr = _image(2)
    view = bgr[:, ::2]
    decoded = cv2.imdecode(np.frombuffer(images.encode_png(view), np.uint8), 1)
    np.testing.assert_array_equal(decoded, view)


def test_an_image_opencv_cannot_encode_is_an_error():
    with pytest.raises((ValueError, cv2.error)):
        images.encode_png(np.zeros((0, 0, 3), np.uint8))


def test_rgb_to_bgr_swaps_the_channels_both_ways():
    rgb = _image(3)
    bgr = images.rgb_to_bgr(rgb)
    assert bgr.flags["C_CONTIGUOUS"]
    np.testing.assert_array_equal(bgr[..., 0], rgb[..., 2])
    np.testing.assert_array_equal(images.rgb_to_bgr(bgr), rgb)
