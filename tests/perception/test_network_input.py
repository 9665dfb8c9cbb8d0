"""A crop as a classifier's input (twin.perception.network_input): resized, normalized."""

from __future__ import annotations

import numpy as np
import pytest
import torch

import cv2

from twin.perception.network_input import (
    IMAGENET_MEAN,
    IMAGENET_STD,
    prepare_crops,
    stacks_exactly,
    to_input,
)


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


@pytest.mark.parametrize("crop_hw, input_hw", [((200, 100), (128, 64)), ((100, 100), (50, 50)),
                                               ((100, 100), (64, 64)), ((200, 100), (100, 50)),
                                               ((200, 100), (150, 75)), ((100, 100), (120, 120))])
def test_crops_resized_in_one_call_are_those_resized_one_by_one(crop_hw, input_hw):
    crops = np.random.default_rng(2).integers(0, 256, (5, *crop_hw, 3), dtype=np.uint8)
    one_by_one = np.stack([cv2.resize(c, input_hw[::-1], interpolation=cv2.INTER_AREA)
                           for c in crops])
    assert np.array_equal(prepare_crops(crops, input_hw), one_by_one)


def test_only_a_shrink_by_a_dyadic_ratio_is_stacked():
    assert stacks_exactly((200, 100), (128, 64)) and stacks_exactly((100, 100), (50, 50))
    assert not stacks_exactly((200, 100), (150, 75))  # 4/3: the rows' positions are rounded
    assert not stacks_exactly((100, 100), (120, 120))  # enlarging interpolates across crops
    assert not stacks_exactly((200, 100), (128, 128))


def test_numpy_and_tensor_batches_give_the_same_input_bit_for_bit():
    batch = np.random.default_rng(4).integers(0, 256, (3, 8, 5, 3), dtype=np.uint8)
    keep = batch.copy()
    from_numpy = to_input(batch)
    assert torch.equal(from_numpy, to_input(torch.from_numpy(batch)))
    assert from_numpy.is_contiguous(memory_format=torch.channels_last)
    assert np.array_equal(batch, keep)
