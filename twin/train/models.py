"""Classifiers for training: an architecture of :mod:`twin.perception.networks`, from scratch or
with ImageNet weights, and its head.

Every model is built from scratch unless ImageNet weights are asked for, either through
torchvision's own loading path (``pretrained="imagenet"``: torchvision's cache in
``$TORCH_HOME``, downloading only if the machine can) or from a local file of a torchvision
state dict. Weights are never required.
"""

from __future__ import annotations

import os
from pathlib import Path

from twin.perception.triton_guard import keep_triton_off_mesa_llvm

keep_triton_off_mesa_llvm()  # again here: twin.train may have been imported before a render
import torch  # noqa: E402
import torchvision  # noqa: E402
from torch import nn  # noqa: E402

from twin.perception.networks import Architecture, get_architecture  # noqa: E402
from twin.train.errors import PretrainedWeightsError  # noqa: E402

__all__ = ["build_model", "head_parameters", "count_parameters"]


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
