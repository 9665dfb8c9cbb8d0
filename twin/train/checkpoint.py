"""Checkpoints: a state dict plus a JSON description, loadable without pickled code.

A checkpoint is a folder with

* ``model.pt``: the model's ``state_dict`` (tensors only; read with ``weights_only=True``);
* ``model.json``: format, architecture, task, classes, network input size, the crop geometry of
  :mod:`twin.perception.crops`, the normalization, how it was trained and its metrics, plus the
  SHA-256 of ``model.pt`` so that a truncated or swapped file is caught on load.

Both files are written to temporary names and renamed, ``model.json`` last, so an interrupted
save leaves the previous checkpoint whole. :class:`Classifier` wraps a loaded checkpoint for
prediction on raw crops, the way recognition uses it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import torch
from torch import nn

from twin.files import sha256_file
from twin.train import models, transforms
from twin.train.errors import CheckpointError
from twin.train.tasks import crop_geometry, get_task

__all__ = ["FORMAT", "FORMAT_VERSION", "save_checkpoint", "read_meta", "load_checkpoint",
           "Classifier"]

FORMAT = "chess-twin-classifier"
FORMAT_VERSION = 1
MODEL_FILE = "model.pt"
META_FILE = "model.json"
_REQUIRED = ("format", "version", "task", "arch", "classes", "input_hw", "normalization",
             "model_sha256")


def save_checkpoint(folder: str | os.PathLike, model: nn.Module, meta: dict) -> Path:
    """Write a checkpoint folder (created if needed).

    Args:
        folder: The checkpoint folder.
        model: The model (its state dict is saved, moved to the CPU).
        meta: ``task``, ``arch``, ``input_hw`` and anything else to record (training settings,
            metrics); format, classes, crop geometry and normalization are filled in.

    Returns:
        The folder.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    task = get_task(meta["task"])
    full = {
        "format": FORMAT,
        "version": FORMAT_VERSION,
        "classes": list(task.classes),
        "crop_hw": list(task.crop_hw),
        "crop_geometry": crop_geometry(),
        "normalization": {"mean": list(transforms.IMAGENET_MEAN),
                          "std": list(transforms.IMAGENET_STD)},
        **meta,
    }
    full["input_hw"] = [int(v) for v in full["input_hw"]]
    state = {k: v.detach().cpu() for k, v in model.state_dict().items()}
    tmp_model = folder / (MODEL_FILE + ".tmp")
    torch.save(state, tmp_model)
    full["model_sha256"] = sha256_file(tmp_model)
    tmp_meta = folder / (META_FILE + ".tmp")
    tmp_meta.write_text(json.dumps(full, indent=2, sort_keys=True))
    os.replace(tmp_model, folder / MODEL_FILE)
    os.replace(tmp_meta, folder / META_FILE)
    return folder


def read_meta(folder: str | os.PathLike) -> dict:
    """Read and check a checkpoint's ``model.json``.

    Raises:
        CheckpointError: Missing folder or file, unreadable JSON, another format or version,
            missing keys.
    """
    folder = Path(folder)
    path = folder / META_FILE
    if not path.is_file():
        raise CheckpointError(f"{folder} is not a checkpoint: {META_FILE} is missing")
    try:
        meta = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise CheckpointError(f"{path} is not readable JSON: {exc}") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not a {FORMAT} checkpoint")
    if meta.get("version") != FORMAT_VERSION:
        raise CheckpointError(f"{path} has format version {meta.get('version')}, "
                              f"this chess-twin reads {FORMAT_VERSION}")
    missing = [k for k in _REQUIRED if k not in meta]
    if missing:
        raise CheckpointError(f"{path} lacks {', '.join(missing)}")
    if tuple(meta["classes"]) != get_task(meta["task"]).classes:
        raise CheckpointError(f"{path}: classes {meta['classes']} are not those of the "
                              f"{meta['task']} task")
    return meta


def load_checkpoint(folder: str | os.PathLike, device: str | torch.device = "cpu"
                    ) -> tuple[nn.Module, dict]:
    """Load a checkpoint: the model (in eval mode, on ``device``) and its description.

    Raises:
        CheckpointError: See :func:`read_meta`; also a missing, truncated or altered
            ``model.pt`` (its SHA-256 differs) or weights that do not fit the architecture.
    """
    folder = Path(folder)
    meta = read_meta(folder)
    weights = folder / MODEL_FILE
    if not weights.is_file():
        raise CheckpointError(f"{weights} is missing")
    if sha256_file(weights) != meta["model_sha256"]:
        raise CheckpointError(f"{weights} is corrupt: its SHA-256 differs from {META_FILE}'s")
    try:
        state = torch.load(weights, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001
        raise CheckpointError(f"cannot read {weights}: {exc}") from None
    model = models.build_model(meta["arch"], len(meta["classes"]))
    try:
        model.load_state_dict(state)
    except (RuntimeError, TypeError) as exc:
        raise CheckpointError(f"{weights} does not fit a {meta['arch']} model: "
                              f"{str(exc).splitlines()[0]}") from None
    return model.to(device).eval(), meta


class Classifier:
    """A loaded checkpoint that classifies raw crops.

    Args:
        folder: The checkpoint folder.
        device: ``"cpu"``, ``"cuda"`` or ``"auto"``.
    """

    def __init__(self, folder: str | os.PathLike, device: str = "auto"):
        if device == "auto":
            device = "cuda" if torch.cuda.is_available() else "cpu"
        self.device = torch.device(device)
        self.folder = Path(folder)
        self.model, self.meta = load_checkpoint(folder, self.device)
        self.classes: tuple[str, ...] = tuple(self.meta["classes"])
        self.input_hw = tuple(self.meta["input_hw"])
        norm = self.meta["normalization"]
        self._mean, self._std = tuple(norm["mean"]), tuple(norm["std"])

    @property
    def task(self) -> str:
        """``"occupancy"`` or ``"piece"``."""
        return self.meta["task"]

    @torch.inference_mode()
    def predict_proba(self, crops: np.ndarray, batch_size: int = 256) -> np.ndarray:
        """Class probabilities (N, classes) of raw uint8 crops (N, H, W, 3) RGB."""
        if len(crops) == 0:
            return np.zeros((0, len(self.classes)), np.float32)
        prepared = transforms.prepare_crops(crops, self.input_hw)
        out = []
        for i in range(0, len(prepared), batch_size):
            x = transforms.to_input(prepared[i:i + batch_size], self._mean, self._std)
            out.append(torch.softmax(self.model(x.to(self.device)).float(), dim=1).cpu().numpy())
        return np.concatenate(out)
