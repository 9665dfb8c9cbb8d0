"""Classifier architectures by name, their heads, and optional ImageNet weights.

The paper's architectures are ``resnet34`` (occupancy) and ``inception_v3`` (pieces); the fast
ones (``small_cnn``, the twin's own plain network, then ``resnet18`` and
``mobilenet_v3_small``) train in reasonable time on a 2-core CPU. Every model
is built from scratch unless ImageNet weights are asked for, either through torchvision's own
loading path (``pretrained="imagenet"``: torchvision's cache in ``$TORCH_HOME``, downloading
only if the machine can) or from a local file of a torchvision state dict. Weights are never
required.

InceptionV3 is built without its auxiliary classifier (``aux_logits=False``): its auxiliary head
needs inputs of 299 px, larger than the 100 x 200 px piece crops. ImageNet normalization is done
by :mod:`twin.train.transforms`, so torchvision's ``transform_input`` is off.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import torch

from twin.train import keep_triton_off_mesa_llvm

keep_triton_off_mesa_llvm()  # again here: twin.train may have been imported before a render
import torchvision  # noqa: E402
from torch import nn  # noqa: E402

from twin.train.errors import PretrainedWeightsError, UnknownArchitectureError
from twin.train.tasks import ARCHITECTURE_NAMES

__all__ = ["Architecture", "ARCHITECTURES", "PAPER_ARCHITECTURES", "FAST_ARCHITECTURES",
           "get_architecture", "build_model", "head_parameters", "count_parameters"]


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
    0.6 M parameters; at 64 x 64 px about 45 M multiply-adds, a third of ResNet-18's.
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
    if weights is not None:
        raise PretrainedWeightsError("small_cnn has no ImageNet weights: train it from scratch")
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
assert tuple(ARCHITECTURES) == ARCHITECTURE_NAMES, "keep twin.train.tasks.ARCHITECTURE_NAMES in step"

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


def _imagenet_weights(arch: Architecture):
    if not arch.weights:
        raise PretrainedWeightsError(f"{arch.name} has no ImageNet weights: train it from scratch")
    enum_name, member = arch.weights.split(".")
    weights = getattr(getattr(torchvision.models, enum_name), member)
    if os.environ.get("TWIN_OFFLINE") == "1":
        cached = Path(torch.hub.get_dir()) / "checkpoints" / Path(weights.url).name
        if not cached.exists():
            raise PretrainedWeightsError(
                f"ImageNet weights for {arch.name} are not in torchvision's cache ({cached}) and "
                f"TWIN_OFFLINE=1 forbids downloading them; pass --pretrained FILE instead")
    return weights


def _load_local(model: nn.Module, path: Path, head: str) -> None:
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any unreadable file is the user's
        raise PretrainedWeightsError(f"cannot read pretrained weights {path}: {exc}") from None
    if isinstance(state, dict) and "state_dict" in state:
        state = state["state_dict"]
    if not isinstance(state, dict):
        raise PretrainedWeightsError(f"{path} holds no state dict")
    own = model.state_dict()
    keep = {k: v for k, v in state.items()
            if k in own and own[k].shape == v.shape and not k.startswith(head + ".")}
    if not keep:
        raise PretrainedWeightsError(f"{path}: no tensor matches the {type(model).__name__} model")
    model.load_state_dict(keep, strict=False)


def build_model(arch: str | Architecture, num_classes: int, pretrained: str | None = None) -> nn.Module:
    """Build a classifier.

    Args:
        arch: Architecture name or object.
        num_classes: Number of outputs.
        pretrained: None (from scratch), ``"imagenet"`` (torchvision's weights, from its cache or
            downloaded), or the path of a file holding a torchvision state dict for this
            architecture (the head is left new).

    Raises:
        UnknownArchitectureError: Unknown name.
        PretrainedWeightsError: Weights asked for that cannot be had.
    """
    arch = get_architecture(arch) if isinstance(arch, str) else arch
    if pretrained is None:
        return arch.build(num_classes, None)
    if pretrained == "imagenet":
        try:
            return arch.build(num_classes, _imagenet_weights(arch))
        except PretrainedWeightsError:
            raise
        except Exception as exc:  # noqa: BLE001 - a failed download or a corrupt cache
            raise PretrainedWeightsError(
                f"cannot load torchvision's ImageNet weights for {arch.name} ({exc}); "
                f"pass --pretrained FILE with a local copy") from None
    path = Path(pretrained).expanduser()
    if not path.is_file():
        raise PretrainedWeightsError(f"pretrained weights file not found: {path}")
    model = arch.build(num_classes, None)
    _load_local(model, path, arch.head)
    return model


def head_parameters(model: nn.Module, arch: str | Architecture) -> list[nn.Parameter]:
    """Return the parameters of the final classifier (the head of phase 1)."""
    arch = get_architecture(arch) if isinstance(arch, str) else arch
    return list(model.get_submodule(arch.head).parameters())


def count_parameters(model: nn.Module) -> int:
    """Return the number of parameters."""
    return sum(p.numel() for p in model.parameters())
