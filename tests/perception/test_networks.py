"""Architectures by name (twin.perception.networks), built from scratch."""

from __future__ import annotations

import pytest
import torch

from twin.perception.errors import UnknownArchitectureError
from twin.perception.networks import (ARCHITECTURES, FAST_ARCHITECTURES, PAPER_ARCHITECTURES,
                                      SmallCNN, build_network, get_architecture)
from twin.perception.tasks import ARCHITECTURE_NAMES


def test_the_names_are_those_the_command_line_lists():
    assert tuple(ARCHITECTURES) == ARCHITECTURE_NAMES
    assert PAPER_ARCHITECTURES == {"occupancy": "resnet34", "piece": "inception_v3"}
    assert set(FAST_ARCHITECTURES) < set(ARCHITECTURES)


def test_an_unknown_name_lists_the_known_ones():
    with pytest.raises(UnknownArchitectureError, match="choose one of resnet34, inception_v3"):
        get_architecture("vgg16")


@pytest.mark.parametrize("name, classes", [("small_cnn", 2), ("resnet18", 12)])
def test_a_built_network_has_its_head_and_answers_per_class(name, classes):
    arch = get_architecture(name)
    model = build_network(name, classes).eval()
    head = model.get_submodule(arch.head)
    assert isinstance(head, torch.nn.Linear) and head.out_features == classes
    side = max(arch.min_side, 32)
    with torch.no_grad():
        out = model(torch.zeros(2, 3, side, side))
    assert out.shape == (2, classes)


def test_small_cnn_is_small_and_has_no_imagenet_weights():
    model = SmallCNN(12)
    assert 0.3e6 < sum(p.numel() for p in model.parameters()) < 1.0e6
    with pytest.raises(ValueError, match="from scratch"):
        get_architecture("small_cnn").build(12, object())
