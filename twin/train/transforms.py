"""The augmentation of the paper's Table B1, batched on tensors, and the networks' input sizes.

Crops are resized and normalized by :mod:`twin.perception.network_input` (:func:`prepare_crops`,
:func:`to_input`), in training, evaluation and recognition alike. Training adds :func:`augment`
between the two, per image but on the whole batch at once:

* colour (SPEC, Table B1): brightness and saturation +-20 %, contrast +-30 %, hue +-20 % of the
  way round the colour circle's quarter (a rotation of the chroma plane by up to +-0.2 x 90 deg);
* geometry: scale 0.8-1.2 and translation -0.03..0.1 of the crop side on each axis, one affine
  warp per image (bilinear, border replicated).

No flips: crops of files a-d are already mirrored so every piece is seen from the same side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F

__all__ = ["Augmentation", "TABLE_B1", "input_size", "augment"]


@dataclass(frozen=True)
class Augmentation:
    """Ranges of the training augmentation (Table B1 of the paper's supplement)."""

    brightness: float = 0.2
    contrast: float = 0.3
    saturation: float = 0.2
    hue: float = 0.2
    scale: tuple[float, float] = (0.8, 1.2)
    translate: tuple[float, float] = (-0.03, 0.1)


TABLE_B1 = Augmentation()


def input_size(crop_hw: tuple[int, int], scale: float, min_side: int = 1) -> tuple[int, int]:
    """Return the network input (height, width) for a crop size and a scale."""
    h, w = (max(min_side, int(round(s * scale))) for s in crop_hw)
    return h, w


def _uniform(g: torch.Generator, n: int, lo: float, hi: float) -> torch.Tensor:
    return lo + (hi - lo) * torch.rand(n, generator=g)


def augment(batch: torch.Tensor, g: torch.Generator, aug: Augmentation = TABLE_B1) -> torch.Tensor:
    """Augment a uint8 (N, h, w, 3) batch; returns uint8 of the same shape.

    Args:
        batch: The prepared crops.
        g: The random generator (training is reproducible from its seed).
        aug: The ranges.
    """
    n = batch.shape[0]
    x = batch.permute(0, 3, 1, 2).float().div_(255.0)  # N, 3, h, w
    col = lambda v: v.view(n, 1, 1, 1)  # noqa: E731
    # brightness
    x = x * col(_uniform(g, n, 1 - aug.brightness, 1 + aug.brightness))
    # contrast, about each image's mean grey
    grey = (0.299 * x[:, 0] + 0.587 * x[:, 1] + 0.114 * x[:, 2]).unsqueeze(1)
    c = col(_uniform(g, n, 1 - aug.contrast, 1 + aug.contrast))
    x = (x - grey.mean(dim=(2, 3), keepdim=True)) * c + grey.mean(dim=(2, 3), keepdim=True)
    # saturation, about each pixel's grey
    grey = (0.299 * x[:, 0] + 0.587 * x[:, 1] + 0.114 * x[:, 2]).unsqueeze(1)
    x = grey + (x - grey) * col(_uniform(g, n, 1 - aug.saturation, 1 + aug.saturation))
    # hue: rotate the chroma plane of YIQ
    theta = _uniform(g, n, -aug.hue, aug.hue) * (math.pi / 2)
    to_yiq = torch.tensor([[0.299, 0.587, 0.114], [0.596, -0.274, -0.322], [0.211, -0.523, 0.312]])
    from_yiq = torch.linalg.inv(to_yiq)
    cos, sin = torch.cos(theta), torch.sin(theta)
    rot = torch.zeros(n, 3, 3)
    rot[:, 0, 0] = 1
    rot[:, 1, 1], rot[:, 1, 2], rot[:, 2, 1], rot[:, 2, 2] = cos, -sin, sin, cos
    mix = from_yiq @ rot @ to_yiq  # N, 3, 3
    x = torch.einsum("nij,njhw->nihw", mix, x).clamp_(0.0, 1.0)
    # scale and translation in one affine warp (normalized coordinates span 2 per side)
    s = _uniform(g, n, *aug.scale)
    tx = _uniform(g, n, *aug.translate) * 2
    ty = _uniform(g, n, *aug.translate) * 2
    affine = torch.zeros(n, 2, 3)
    affine[:, 0, 0] = 1 / s
    affine[:, 1, 1] = 1 / s
    affine[:, 0, 2] = -tx / s
    affine[:, 1, 2] = -ty / s
    grid = F.affine_grid(affine, list(x.shape), align_corners=False)
    x = F.grid_sample(x, grid, mode="bilinear", padding_mode="border", align_corners=False)
    return (x * 255.0).round_().clamp_(0, 255).to(torch.uint8).permute(0, 2, 3, 1).contiguous()
