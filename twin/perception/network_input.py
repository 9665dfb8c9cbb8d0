"""How a crop becomes a classifier's input: resized, then normalized with ImageNet's statistics.

Every crop goes through :func:`prepare_crops` (resize to the network's input size with
OpenCV's area filter), in training, evaluation and recognition alike, then :func:`to_input`
(float, ImageNet normalization). Training adds its augmentation between the two
(:func:`twin.train.transforms.augment`).
"""

from __future__ import annotations

from fractions import Fraction

from twin.perception.triton_guard import keep_triton_off_mesa_llvm

keep_triton_off_mesa_llvm()  # before torch: a render may have loaded Mesa's LLVM
import cv2  # noqa: E402
import numpy as np  # noqa: E402
import torch  # noqa: E402

__all__ = ["IMAGENET_MEAN", "IMAGENET_STD", "stacks_exactly", "prepare_crops", "to_input"]

#: ImageNet normalization (torchvision's), recorded in every checkpoint.
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def stacks_exactly(crop_hw: tuple[int, int], input_hw: tuple[int, int]) -> bool:
    """Whether crops of size ``crop_hw`` can be resized to ``input_hw`` stacked in one image.

    OpenCV's area filter shrinks by giving each output row the source rows it covers. Crops
    stacked one above the other give the same pixels as crops resized one by one when the
    filter shrinks in both directions (enlarging, OpenCV interpolates across the rows of
    neighbouring crops), no output row straddles two crops, and the filter's row positions are
    exact in binary floating point: ``crop_h / input_h`` is a dyadic fraction (2 for
    100 -> 50 px, 1.5625 for 200 -> 128 px).
    """
    (crop_h, crop_w), (h, w) = crop_hw, input_hw
    if crop_h < h or crop_w < w:
        return False
    ratio = Fraction(crop_h, h)
    return ratio.denominator & (ratio.denominator - 1) == 0


def prepare_crops(crops: np.ndarray, input_hw: tuple[int, int]) -> np.ndarray:
    """Resize uint8 crops (N, H, W, 3) to the input size (N, h, w, 3), uint8, area filter.

    Where :func:`stacks_exactly` allows it the crops are resized in one call, stacked into one
    tall image (the same pixels as one call per crop, without the per-call overhead).
    """
    crops = np.asarray(crops)
    if crops.ndim != 4 or crops.shape[-1] != 3:
        raise ValueError(f"crops must be (N, H, W, 3), got {crops.shape}")
    h, w = input_hw
    if crops.shape[1:3] == (h, w):
        return np.ascontiguousarray(crops, dtype=np.uint8)
    n, crop_h, crop_w = crops.shape[:3]
    if n and stacks_exactly((crop_h, crop_w), (h, w)):
        tall = np.ascontiguousarray(crops, dtype=np.uint8).reshape(n * crop_h, crop_w, 3)
        return cv2.resize(tall, (w, n * h), interpolation=cv2.INTER_AREA).reshape(n, h, w, 3)
    out = np.empty((n, h, w, 3), np.uint8)
    for i, crop in enumerate(crops):
        out[i] = cv2.resize(crop, (w, h), interpolation=cv2.INTER_AREA)
    return out


def to_input(batch: torch.Tensor | np.ndarray, mean=IMAGENET_MEAN, std=IMAGENET_STD) -> torch.Tensor:
    """uint8 (N, h, w, 3) -> normalized float (N, 3, h, w).

    The result is a channels-last view of the pixels (strides (h*w*3, 1, w*3, 3)). A numpy
    batch is normalized by numpy, in the same float32 steps as a tensor (the same values, bit
    for bit), without torch's thread pool, which on a shared two-core machine costs more than
    it saves on this small work.
    """
    if isinstance(batch, np.ndarray):
        x = np.array(batch, dtype=np.float32)  # a copy: the caller's batch is left alone
        x /= np.float32(255.0)
        x -= np.asarray(mean, dtype=np.float32)
        x /= np.asarray(std, dtype=np.float32)
        return torch.from_numpy(x).permute(0, 3, 1, 2)
    x = torch.as_tensor(batch)
    x = x.permute(0, 3, 1, 2).float().div_(255.0)
    m = torch.tensor(mean, dtype=x.dtype).view(1, 3, 1, 1)
    s = torch.tensor(std, dtype=x.dtype).view(1, 3, 1, 1)
    return (x - m) / s
