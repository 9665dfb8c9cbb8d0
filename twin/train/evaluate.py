"""Evaluation of a classifier on crops: accuracy, loss, confusion matrix and its picture."""

from __future__ import annotations

import os
from collections.abc import Sequence

import cv2
import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from twin.train.data import CropArrays
from twin.perception.network_input import to_input

__all__ = ["predict_logits", "evaluate", "confusion_matrix", "draw_confusion"]


@torch.inference_mode()
def predict_logits(model: nn.Module, arrays: CropArrays, batch_size: int = 256,
                   device: torch.device | str = "cpu", amp: bool = False) -> torch.Tensor:
    """Logits (N, classes) of prepared crops, the model in eval mode."""
    was_training = model.training
    model.eval()
    out = []
    device = torch.device(device)
    for i in range(0, len(arrays), batch_size):
        x = to_input(arrays.x[i:i + batch_size]).to(device)
        with torch.autocast(device.type, dtype=torch.bfloat16, enabled=amp):
            out.append(model(x).float().cpu())
    model.train(was_training)
    return torch.cat(out) if out else torch.zeros(0, 0)


def confusion_matrix(y_true: np.ndarray, y_pred: np.ndarray, n: int) -> np.ndarray:
    """(n, n) counts: row = true class, column = predicted class."""
    m = np.zeros((n, n), np.int64)
    np.add.at(m, (np.asarray(y_true, int), np.asarray(y_pred, int)), 1)
    return m


def evaluate(model: nn.Module, arrays: CropArrays, classes: Sequence[str],
             device: torch.device | str = "cpu", amp: bool = False) -> dict:
    """Accuracy, mean cross-entropy and confusion matrix of a model on crops.

    Returns:
        ``{"n", "accuracy", "loss", "errors", "confusion"}`` (confusion as nested lists) and
        ``"pred"``, the predicted class per crop (an array, not for JSON).
    """
    if len(arrays) == 0:
        return {"n": 0, "accuracy": float("nan"), "loss": float("nan"), "errors": 0,
                "confusion": [[0] * len(classes) for _ in classes], "pred": np.zeros(0, int)}
    logits = predict_logits(model, arrays, device=device, amp=amp)
    y = torch.as_tensor(arrays.y)
    loss = float(F.cross_entropy(logits, y))
    pred = logits.argmax(1).numpy()
    correct = int((pred == arrays.y).sum())
    return {"n": len(arrays), "accuracy": correct / len(arrays), "loss": loss,
            "errors": len(arrays) - correct,
            "confusion": confusion_matrix(arrays.y, pred, len(classes)).tolist(), "pred": pred}


def draw_confusion(matrix: np.ndarray, classes: Sequence[str], path: str | os.PathLike,
                   title: str = "") -> None:
    """Write a confusion matrix as a PNG: rows true, columns predicted, shaded by row share."""
    m = np.asarray(matrix, float)
    n = len(classes)
    cell, left, top = 56, 110, 90
    img = np.full((top + n * cell + 20, left + n * cell + 20, 3), 255, np.uint8)
    share = m / np.maximum(m.sum(1, keepdims=True), 1)
    font = cv2.FONT_HERSHEY_SIMPLEX
    for i in range(n):
        for j in range(n):
            x0, y0 = left + j * cell, top + i * cell
            shade = int(255 - 200 * share[i, j])
            colour = (shade, shade, 255) if i != j else (shade, 255, shade)
            cv2.rectangle(img, (x0, y0), (x0 + cell, y0 + cell), colour, -1)
            cv2.rectangle(img, (x0, y0), (x0 + cell, y0 + cell), (180, 180, 180), 1)
            text = str(int(m[i, j]))
            (tw, th), _ = cv2.getTextSize(text, font, 0.4, 1)
            cv2.putText(img, text, (x0 + (cell - tw) // 2, y0 + (cell + th) // 2), font, 0.4,
                        (0, 0, 0), 1, cv2.LINE_AA)
        cv2.putText(img, str(classes[i]), (8, top + i * cell + cell // 2 + 5), font, 0.5,
                    (0, 0, 0), 1, cv2.LINE_AA)
        cv2.putText(img, str(classes[i])[:6], (left + i * cell + 4, top - 10), font, 0.45,
                    (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, (title + "  " if title else "") + "rows: true, columns: predicted",
                (8, 30), font, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
    if not cv2.imwrite(str(path), img):
        raise OSError(f"cannot write {path}")
