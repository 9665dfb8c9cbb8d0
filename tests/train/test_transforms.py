"""The Table B1 augmentation and the networks' input sizes (twin.train.transforms)."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from twin.perception.errors import TrainingDataError
from twin.perception.network_input import prepare_crops
from twin.perception.tasks import OCCUPANCY, PIECE, get_task
from twin.train.transforms import TABLE_B1, Augmentation, augment, input_size


def test_tasks_and_sizes():
    assert OCCUPANCY.classes == ("empty", "occupied") and OCCUPANCY.crop_hw == (100, 100)
    assert PIECE.crop_hw == (200, 100) and len(PIECE.classes) == 12
    assert input_size(PIECE.crop_hw, 0.64) == (128, 64)
    assert input_size((100, 100), 0.5, min_side=75) == (75, 75)
    with pytest.raises(TrainingDataError):
        get_task("bishops")


def test_input_size_rounds_each_side():
    assert input_size((100, 100), 0.325) == (32, 32)  # 32.5 rounds to the even 32
    assert input_size((200, 100), 1.0) == (200, 100)
    assert input_size((3, 3), 0.1) == (1, 1)  # never below one pixel


def test_table_b1_ranges():
    assert (TABLE_B1.brightness, TABLE_B1.contrast, TABLE_B1.saturation, TABLE_B1.hue) == \
        (0.2, 0.3, 0.2, 0.2)
    assert TABLE_B1.scale == (0.8, 1.2) and TABLE_B1.translate == (-0.03, 0.1)


def test_augmentation_is_seeded_and_changes_pixels(toy_arrays):
    batch = torch.from_numpy(toy_arrays(3, (40, 20), 2).x)
    a = augment(batch, torch.Generator().manual_seed(1))
    b = augment(batch, torch.Generator().manual_seed(1))
    c = augment(batch, torch.Generator().manual_seed(2))
    assert a.shape == batch.shape and a.dtype == torch.uint8
    assert torch.equal(a, b) and not torch.equal(a, c)
    assert (a.float() - batch.float()).abs().mean() > 2
    none = Augmentation(0.0, 0.0, 0.0, 0.0, (1.0, 1.0), (0.0, 0.0))
    same = augment(batch, torch.Generator().manual_seed(1), none)
    assert (same.float() - batch.float()).abs().max() <= 2


def test_brightness_alone_scales_every_channel_alike():
    flat = torch.full((1, 8, 8, 3), 100, dtype=torch.uint8)
    only = Augmentation(0.5, 0.0, 0.0, 0.0, (1.0, 1.0), (0.0, 0.0))
    out = augment(flat, torch.Generator().manual_seed(0), only).float()
    assert float(out.max() - out.min()) <= 1  # a flat grey stays flat and grey
    assert 50 <= float(out.mean()) <= 150


def test_prepare_crops_resizes_and_checks_shape():
    crops = np.zeros((3, 200, 100, 3), np.uint8)
    assert prepare_crops(crops, (128, 64)).shape == (3, 128, 64, 3)
    with pytest.raises(ValueError):
        prepare_crops(np.zeros((3, 200, 100), np.uint8), (128, 64))
