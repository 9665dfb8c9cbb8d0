"""Writing checkpoints: a state dict plus a JSON description, loadable without pickled code.

The format (``model.pt`` and ``model.json``) and its reading are in
:mod:`twin.perception.classifier`; training writes it here. Both files are written atomically
(:func:`twin.files.write_atomic`), ``model.pt`` first and ``model.json``, which records
``model.pt``'s SHA-256, last: a save interrupted before ``model.json`` is renamed leaves the
previous description, whose SHA-256 check then refuses the new weights on load.
"""

from __future__ import annotations

import os
from pathlib import Path

import torch
from torch import nn

from twin.files import sha256_file, write_atomic, write_json_atomic
from twin.perception import network_input
from twin.perception.classifier import FORMAT, FORMAT_VERSION, META_FILE, MODEL_FILE
from twin.perception.tasks import crop_geometry, get_task

__all__ = ["STORED_DTYPES", "save_checkpoint"]

#: How the weights may be stored.
STORED_DTYPES = {"float32": torch.float32, "float16": torch.float16}


def save_checkpoint(folder: str | os.PathLike, model: nn.Module, meta: dict,
                    weights_dtype: str = "float32") -> Path:
    """Write a checkpoint folder (created if needed).

    Args:
        folder: The checkpoint folder.
        model: The model (its state dict is saved, moved to the CPU).
        meta: ``task``, ``arch``, ``input_hw`` and anything else to record (training settings,
            metrics); format, classes, crop geometry and normalization are filled in.
        weights_dtype: ``"float32"``, or ``"float16"`` to store the floating-point tensors at
            half the size (loading casts them back into the float32 network); integer
            buffers are kept as they are. Recorded as ``weights_dtype``.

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
        "normalization": {"mean": list(network_input.IMAGENET_MEAN),
                          "std": list(network_input.IMAGENET_STD)},
        **meta,
    }
    full["input_hw"] = [int(v) for v in full["input_hw"]]
    if weights_dtype not in STORED_DTYPES:
        raise ValueError(f"weights_dtype must be one of {tuple(STORED_DTYPES)}, got {weights_dtype!r}")
    full["weights_dtype"] = weights_dtype
    dtype = STORED_DTYPES[weights_dtype]
    state = {k: (v.detach().cpu().to(dtype) if v.is_floating_point() else v.detach().cpu())
             for k, v in model.state_dict().items()}
    weights = write_atomic(folder / MODEL_FILE, lambda tmp: torch.save(state, tmp))
    full["model_sha256"] = sha256_file(weights)
    write_json_atomic(folder / META_FILE, full, sort_keys=True)
    return folder
