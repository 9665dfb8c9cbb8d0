"""Classifier architectures by name and their heads, built from scratch.

The paper's architectures are ``resnet34`` (occupancy) and ``inception_v3`` (pieces); the fast
ones (``small_cnn``, the twin's own plain network, then ``resnet18`` and
``mobilenet_v3_small``) train in reasonable time on a 2-core CPU. Loading a checkpoint
(:mod:`twin.perception.classifier`) rebuilds its network here with :func:`build_network`;
training (:mod:`twin.train.models`) adds the optional ImageNet weights, which each
:class:`Architecture` names.

InceptionV3 is built without its auxiliary classifier (``aux_logits=False``): its auxiliary head
needs inputs of 299 px, larger than the 100 x 200 px piece crops. ImageNet normalization is done
by :mod:`twin.perception.network_input`, so torchvision's ``transform_input`` is off.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from dataclasses import dataclass

from twin.perception.triton_guard import keep_triton_off_mesa_llvm

keep_triton_off_mesa_llvm()  # before torch(vision): a render may have loaded Mesa's LLVM
import torch  # noqa: E402
import torchvision  # noqa: E402
from torch import nn  # noqa: E402
from torch.nn.utils.fusion import fuse_conv_bn_eval  # noqa: E402

from twin.perception.errors import UnknownArchitectureError  # noqa: E402
from twin.perception.tasks import ARCHITECTURE_NAMES  # noqa: E402

__all__ = ["Architecture", "ARCHITECTURES", "PAPER_ARCHITECTURES", "FAST_ARCHITECTURES",
           "SmallCNN", "get_architecture", "build_network", "inference_network"]


@dataclass(frozen=True)
class Architecture:
    """An architecture the trainer can build.

    Attributes:
        name: Its name on the command line.
        build: ``build(num_classes, imagenet_weights_or_None) -> nn.Module``.
        head: Name of the final classifier module (the head trained in phase 1).
        weights: The torchvision weights enum member name of its ImageNet weights.
        input_scale: Default input size as a share of the crop size (the crop is resized).
        min_side: Smallest input side the network accepts.
    """

    name: str
    build: Callable[[int, object], nn.Module]
    head: str
    weights: str
    input_scale: float = 1.0
    min_side: int = 32


def _resnet(depth: int):
    def build(num_classes: int, weights) -> nn.Module:
        model = getattr(torchvision.models, f"resnet{depth}")(weights=weights)
        model.fc = nn.Linear(model.fc.in_features, num_classes)
        return model
    return build


def _inception(num_classes: int, weights) -> nn.Module:
    if weights is None:
        return torchvision.models.inception_v3(weights=None, aux_logits=False, init_weights=True,
                                               transform_input=False, num_classes=num_classes)
    model = torchvision.models.inception_v3(weights=weights, aux_logits=True, transform_input=False)
    model.aux_logits = False
    model.AuxLogits = None
    model.fc = nn.Linear(model.fc.in_features, num_classes)
    return model


class SmallCNN(nn.Module):
    """A plain five-stage convolutional network for a 2-core CPU (the twin's own, not the paper's).

    Stages of 3x3 convolution, batch norm and ReLU (two convolutions in the last three), each
    followed by 2x2 max pooling; global average pooling; dropout; a linear head ``fc``. About
    0.84 M parameters (838,428 with the 12 piece classes); at 64 x 64 px about 45 M multiply-adds,
    a third of ResNet-18's.
    """

    def __init__(self, num_classes: int, widths: tuple[int, ...] = (16, 32, 64, 128, 192)):
        super().__init__()
        layers: list[nn.Module] = []
        c_in = 3
        for i, c in enumerate(widths):
            for j in range(1 if i < 2 else 2):
                layers += [nn.Conv2d(c_in if j == 0 else c, c, 3, padding=1, bias=False),
                           nn.BatchNorm2d(c), nn.ReLU(inplace=True)]
            layers.append(nn.MaxPool2d(2, ceil_mode=True))
            c_in = c
        self.features = nn.Sequential(*layers)
        self.pool = nn.AdaptiveAvgPool2d(1)
        self.dropout = nn.Dropout(0.2)
        self.fc = nn.Linear(c_in, num_classes)
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_normal_(m.weight, mode="fan_out", nonlinearity="relu")

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fc(self.dropout(torch.flatten(self.pool(self.features(x)), 1)))


def _small_cnn(num_classes: int, weights) -> nn.Module:
    if weights is not None:  # twin.train.models refuses ImageNet weights for it before this
        raise ValueError("small_cnn has no ImageNet weights: train it from scratch")
    return SmallCNN(num_classes)


def _mobilenet_small(num_classes: int, weights) -> nn.Module:
    model = torchvision.models.mobilenet_v3_small(weights=weights)
    last = model.classifier[-1]
    model.classifier[-1] = nn.Linear(last.in_features, num_classes)
    return model


ARCHITECTURES: dict[str, Architecture] = {
    a.name: a for a in (
        Architecture("resnet34", _resnet(34), "fc", "ResNet34_Weights.IMAGENET1K_V1"),
        Architecture("inception_v3", _inception, "fc", "Inception_V3_Weights.IMAGENET1K_V1",
                     min_side=75),
        Architecture("resnet18", _resnet(18), "fc", "ResNet18_Weights.IMAGENET1K_V1",
                     input_scale=0.64),
        Architecture("mobilenet_v3_small", _mobilenet_small, "classifier.3",
                     "MobileNet_V3_Small_Weights.IMAGENET1K_V1"),
        Architecture("small_cnn", _small_cnn, "fc", "", input_scale=0.5),
    )
}
assert tuple(ARCHITECTURES) == ARCHITECTURE_NAMES, \
    "keep twin.perception.tasks.ARCHITECTURE_NAMES in step"

#: The paper's choice per task.
PAPER_ARCHITECTURES = {"occupancy": "resnet34", "piece": "inception_v3"}
#: Fast architectures for a CPU.
FAST_ARCHITECTURES = ("small_cnn", "resnet18", "mobilenet_v3_small")


def get_architecture(name: str) -> Architecture:
    """Return an architecture by name.

    Raises:
        UnknownArchitectureError: An unknown name (the message lists the known ones).
    """
    try:
        return ARCHITECTURES[name]
    except KeyError:
        raise UnknownArchitectureError(
            f"unknown architecture {name!r}: choose one of {', '.join(ARCHITECTURES)}") from None


def build_network(arch: str | Architecture, num_classes: int) -> nn.Module:
    """Build a classifier from scratch (new weights), as a checkpoint's weights are loaded into.

    Raises:
        UnknownArchitectureError: Unknown name.
    """
    arch = get_architecture(arch) if isinstance(arch, str) else arch
    return arch.build(num_classes, None)


def _fuse_sequential(seq: nn.Sequential) -> nn.Sequential:
    """``seq`` with every Conv2d directly followed by a BatchNorm2d folded into one Conv2d."""
    layers, children = [], list(seq)
    i = 0
    while i < len(children):
        layer = children[i]
        if (isinstance(layer, nn.Conv2d) and i + 1 < len(children)
                and isinstance(children[i + 1], nn.BatchNorm2d)):
            layers.append(fuse_conv_bn_eval(layer, children[i + 1]))
            i += 2
            continue
        layers.append(_fuse_children(layer))
        i += 1
    return nn.Sequential(*layers)


def _fuse_children(module: nn.Module) -> nn.Module:
    """``module`` with the conv + batch norm pairs of every plain ``nn.Sequential`` in it fused."""
    if type(module) is nn.Sequential:
        return _fuse_sequential(module)
    for name, child in module.named_children():
        setattr(module, name, _fuse_children(child))
    return module


def inference_network(model: nn.Module) -> nn.Module:
    """Return a copy of an eval-mode network made faster for inference on a CPU.

    Each batch norm that directly follows a convolution in a plain ``nn.Sequential`` (all of
    :class:`SmallCNN`'s; torchvision's blocks keep theirs) is folded into that convolution's weights and bias, and the weights are
    stored channels-last, the layout oneDNN's convolutions run fastest in (feed the network
    channels-last inputs). The outputs equal the original's up to float rounding (about 1e-6 on
    the logits). The original is left as it is.
    """
    if model.training:
        raise ValueError("inference_network needs a model in eval mode")
    fused = _fuse_children(copy.deepcopy(model)).eval()
    return fused.to(memory_format=torch.channels_last)
