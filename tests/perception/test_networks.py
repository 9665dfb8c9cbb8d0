"""Architectures by name (twin.perception.networks), built from scratch."""

from __future__ import annotations

import pytest
import torch

from twin.perception.errors import UnknownArchitectureError
from twin.perception.networks import (ARCHITECTURES, FAST_ARCHITECTURES, PAPER_ARCHITECTURES,
                                      SmallCNN, build_network, get_architecture,
                                      inference_network)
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


def test_the_inference_network_folds_the_batch_norms_and_answers_as_the_model():
    torch.manual_seed(0)
    model = SmallCNN(12)
    for m in model.modules():  # trained-looking statistics, so that folding them is not a no-op
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
            m.weight.data.uniform_(0.5, 1.5)
            m.bias.data.uniform_(-0.2, 0.2)
    model.eval()
    with pytest.raises(ValueError, match="eval"):
        inference_network(SmallCNN(2))
    fast = inference_network(model)
    kinds = [type(m) for m in fast.modules()]
    assert torch.nn.BatchNorm2d not in kinds and kinds.count(torch.nn.Conv2d) == 8
    assert sum(isinstance(m, torch.nn.BatchNorm2d) for m in model.modules()) == 8  # left as it was
    conv = next(m for m in fast.modules() if isinstance(m, torch.nn.Conv2d))
    assert conv.weight.is_contiguous(memory_format=torch.channels_last)
    x = torch.randn(4, 3, 64, 48)
    with torch.inference_mode():
        expected, got = model(x), fast(x.contiguous(memory_format=torch.channels_last))
    torch.testing.assert_close(got, expected, atol=1e-4, rtol=1e-4)
    resnet = build_network("resnet18", 2).eval()  # its blocks keep their batch norms
    with torch.inference_mode():
        torch.testing.assert_close(inference_network(resnet)(x), resnet(x), atol=1e-4, rtol=1e-4)
