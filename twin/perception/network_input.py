"""How a crop becomes a classifier's input: resized, then normalized with ImageNet's statistics.

Every crop goes through :func:`prepare_crops` (resize to the network's input size with
OpenCV's area filter), in training, evaluation and recognition alike, then :func:`to_input`
(float, ImageNet normalization). Training adds its augmentation between the two
(:func:`twin.train.transforms.augment`).
"""

from __future__ import annotations

from twin.perception.triton_guard import keep_triton_off_mesa_llvm

keep_triton_off_mesa_llvm()  # before torch: a render may have loaded Mesa's LLVM
import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

__all__ = ["IMAGENET_MEAN", "IMAGENET_STD", "prepare_crops", "to_input"]

#: ImageNet normalization (torchvision's), recorded in every checkpoint.
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def prepare_crops(crops: np.ndarray, input_hw: tuple[int, int]) -> np.ndarray:
    """Resize uint8 crops (N, H, W, 3) to the input size (N, h, w, 3), uint8, area filter."""
    crops = np.asarray(crops)
    if crops.ndim != 4 or crops.shape[-1] != 3:
        raise ValueError(f"crops must be (N, H, W, 3), got {crops.shape}")
    h, w = input_hw
    if crops.shape[1:3] == (h, w):
        return np.ascontiguousarray(crops, dtype=np.uint8)
    out = np.empty((len(crops), h, w, 3), np.uint8)
    for i, crop in enumerate(crops):
        out[i] = cv2.resize(crop, (w, h), interpolation=cv2.INTER_AREA)
    return out


def to_input(batch: torch.Tensor | np.ndarray, mean=IMAGENET_MEAN, std=IMAGENET_STD) -> torch.Tensor:
    """uint8 (N, h, w, 3) -> normalized float (N, 3, h, w)."""
    x = torch.as_tensor(batch)
    x = x.permute(0, 3, 1, 2).float().div_(255.0)
    m = torch.tensor(mean, dtype=x.dtype).view(1, 3, 1, 1)
    s = torch.tensor(std, dtype=x.dtype).view(1, 3, 1, 1)
    return (x - m) / s
