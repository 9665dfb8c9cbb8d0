"""Evaluation of a classifier on crops: accuracy, loss and confusion matrix (drawn by
:func:`twin.train.plots.draw_confusion`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from twin.train.data import CropArrays
from twin.perception.network_input import to_input

__all__ = ["predict_logits", "evaluate", "confusion_matrix"]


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
