"""A crop as a classifier's input (twin.perception.network_input): resized, normalized."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from twin.perception.network_input import IMAGENET_MEAN, IMAGENET_STD, prepare_crops, to_input


def test_crops_are_resized_with_the_area_filter():
    crops = np.zeros((2, 100, 100, 3), np.uint8)
    crops[:, :50] = 200  # top half bright
    out = prepare_crops(crops, (50, 25))
    assert out.shape == (2, 50, 25, 3) and out.dtype == np.uint8
    assert out[:, :25].min() == 200 and out[:, 25:].max() == 0  # no ringing across the edge


def test_crops_of_the_input_size_pass_unchanged():
    crops = np.random.default_rng(0).integers(0, 256, (3, 20, 10, 3), dtype=np.uint8)
    assert np.array_equal(prepare_crops(crops, (20, 10)), crops)


def test_bad_crops_are_refused():
    with pytest.raises(ValueError, match=r"\(N, H, W, 3\)"):
        prepare_crops(np.zeros((100, 100, 3), np.uint8), (50, 50))


def test_input_is_channels_first_and_normalized_with_imagenets_statistics():
    pixel = np.round(np.array(IMAGENET_MEAN) * 255).astype(np.uint8)
    batch = np.tile(pixel, (1, 4, 6, 1))
    x = to_input(batch)
    assert x.shape == (1, 3, 4, 6) and x.dtype == torch.float32
    assert x.abs().max() < 0.01  # the mean maps to 0
    white = to_input(np.full((1, 1, 1, 3), 255, np.uint8)).flatten()
    expected = (1 - np.array(IMAGENET_MEAN)) / np.array(IMAGENET_STD)
    np.testing.assert_allclose(white.numpy(), expected, rtol=1e-6)
