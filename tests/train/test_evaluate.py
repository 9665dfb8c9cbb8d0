"""Evaluation (twin.train.evaluate): logits in eval mode, accuracy, loss and confusion matrix of
a model whose answers are known, and the confusion matrix's picture."""

from __future__ import annotations

import math

import numpy as np
import torch
from torch import nn

from twin.train.data import CropArrays
from twin.train.evaluate import confusion_matrix, evaluate, predict_logits


class RedOrBlue(nn.Module):
    """Answers class 0 where the red channel is brighter than the blue, else class 1."""

    def __init__(self):
        super().__init__()
        self.scale = nn.Parameter(torch.tensor(10.0))
        self.modes: list[bool] = []

    def forward(self, x):
        self.modes.append(self.training)
        red, blue = x[:, 0].mean((1, 2)), x[:, 2].mean((1, 2))
        return self.scale * torch.stack([red - blue, blue - red], 1)


def test_confusion_matrix_counts_true_rows_and_predicted_columns():
    m = confusion_matrix(np.array([0, 0, 1, 2, 2]), np.array([0, 1, 1, 2, 0]), 3)
    assert m.tolist() == [[1, 1, 0], [0, 1, 0], [1, 0, 1]]
    assert m.sum() == 5 and np.trace(m) == 3


def test_evaluate_a_model_whose_answers_are_known(toy_arrays):
    # toy class 0 is red-ish (R 40, B 200), class 1 blue-ish (R 220, B 50): RedOrBlue swaps them
    data = toy_arrays(3, (8, 8), 2)
    model = RedOrBlue().train()
    ev = evaluate(model, data, ("a", "b"))
    assert ev["n"] == 6 and ev["accuracy"] == 0.0 and ev["errors"] == 6
    assert ev["confusion"] == [[0, 3], [3, 0]]
    assert ev["pred"].tolist() == [1, 1, 1, 0, 0, 0]
    assert ev["loss"] > math.log(2)  # worse than a guess
    assert model.training and model.modes == [False]  # evaluated in eval mode, then restored
    flipped = CropArrays(data.x, 1 - data.y, data.sample, data.square)
    assert evaluate(model, flipped, ("a", "b"))["accuracy"] == 1.0


def test_predict_logits_in_batches_and_on_nothing(toy_arrays):
    data = toy_arrays(3, (8, 8), 2)
    model = RedOrBlue()
    whole = predict_logits(model, data)
    assert torch.allclose(predict_logits(model, data, batch_size=4), whole)
    assert len(model.modes) == 3  # one call, then two batches
    empty = CropArrays.concat([], (8, 8))
    assert predict_logits(model, empty).numel() == 0
    ev = evaluate(model, empty, ("a", "b"))
    assert ev["n"] == 0 and math.isnan(ev["accuracy"]) and ev["confusion"] == [[0, 0], [0, 0]]
