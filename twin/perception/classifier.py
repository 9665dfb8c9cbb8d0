"""Reading a classifier checkpoint, and :class:`Classifier`, a loaded one that classifies crops.

A checkpoint is a folder with

* ``model.pt``: the model's ``state_dict`` (tensors only; read with ``weights_only=True``);
* ``model.json``: format, architecture, task, classes, network input size, the crop geometry of
  :mod:`twin.perception.crops`, the normalization, how it was trained and its metrics, plus the
  SHA-256 of ``model.pt`` so that a truncated or swapped file is caught on load.

Training writes them (:func:`twin.train.checkpoint.save_checkpoint`); recognition reads them
here, the network rebuilt by :mod:`twin.perception.networks`, without pickled code.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from twin.perception.triton_guard import keep_triton_off_mesa_llvm

keep_triton_off_mesa_llvm()  # before torch: a render may have loaded Mesa's LLVM
import numpy as np  # noqa: E402
import torch  # noqa: E402
from torch import nn  # noqa: E402

from twin.files import sha256_file  # noqa: E402
from twin.perception import network_input, networks  # noqa: E402
from twin.perception.errors import CheckpointError  # noqa: E402
from twin.perception.tasks import get_task  # noqa: E402

__all__ = ["FORMAT", "FORMAT_VERSION", "MODEL_FILE", "META_FILE", "read_meta", "load_checkpoint",
           "Classifier"]

FORMAT = "chess-twin-classifier"
FORMAT_VERSION = 1
MODEL_FILE = "model.pt"
META_FILE = "model.json"
_REQUIRED = ("format", "version", "task", "arch", "classes", "input_hw", "normalization",
             "model_sha256")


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
    model = networks.build_network(meta["arch"], len(meta["classes"]))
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
        elif device == "cuda" and not torch.cuda.is_available():
            raise CheckpointError("--device cuda: torch sees no CUDA device on this machine; "
                                  "use --device cpu or auto")
        self.device = torch.device(device)
        self.folder = Path(folder)
        self.model, self.meta = load_checkpoint(folder, self.device)
        #: What :meth:`predict_proba` runs: the model with its batch norms folded, channels-last
        #: (:func:`twin.perception.networks.inference_network`).
        self.network = networks.inference_network(self.model)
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
        prepared = network_input.prepare_crops(crops, self.input_hw)
        out = []
        for i in range(0, len(prepared), batch_size):
            x = network_input.to_input(prepared[i:i + batch_size], self._mean, self._std)
            x = x.to(self.device).contiguous(memory_format=torch.channels_last)
            out.append(torch.softmax(self.network(x).float(), dim=1).cpu().numpy())
        return np.concatenate(out)
