"""The classifiers that ship with the package, and the choice between them and a user's own.

The shipped weights live in ``twin/perception/weights/``: a models folder like any other
(``occupancy/`` and ``piece/``, each a checkpoint of :mod:`twin.perception.classifier`, whose
loading checks the format version and the SHA-256 of the weights), beside its model card
(``card.json`` and its rendering ``MODEL_CARD.md``: data, recipe, figures, hashes, licence).
``twin models export`` writes them (:mod:`twin.train.export`); ``twin recognize`` and ``twin
play`` read them when no ``--models DIR`` is given.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from twin.perception.errors import CheckpointError

__all__ = ["SHIPPED_DIR", "CARD_JSON", "CARD_MARKDOWN", "TASKS", "shipped_models", "resolve_models",
           "read_card"]

#: Where the package keeps its weights.
SHIPPED_DIR = Path(__file__).resolve().parent / "weights"
#: The model card, machine-readable, and the same as a page.
CARD_JSON = "card.json"
CARD_MARKDOWN = "MODEL_CARD.md"
#: One checkpoint per task in a models folder.
TASKS = ("occupancy", "piece")


def shipped_models() -> Path:
    """Return the folder of the shipped classifiers.

    Raises:
        CheckpointError: This install holds no shipped weights (a checkout without them, or a
            package built without its data files).
    """
    missing = [t for t in TASKS if not (SHIPPED_DIR / t / "model.json").is_file()]
    if missing:
        raise CheckpointError(f"this install of chess-twin has no shipped {' or '.join(missing)} "
                              f"weights in {SHIPPED_DIR}: reinstall the package, or give "
                              f"--models DIR (trained with twin train)")
    return SHIPPED_DIR


def resolve_models(models: str | os.PathLike | None) -> Path:
    """The user's models folder when given (it must exist), else the shipped one."""
    if models is None:
        return shipped_models()
    folder = Path(models)
    if not folder.is_dir():
        raise CheckpointError(f"models folder not found: {folder}")
    return folder


def read_card(folder: str | os.PathLike | None = None) -> dict:
    """Return a models folder's ``card.json`` (the shipped one by default).

    Raises:
        CheckpointError: No card, or not readable JSON.
    """
    path = Path(folder or SHIPPED_DIR) / CARD_JSON
    if not path.is_file():
        raise CheckpointError(f"no model card: {path} is missing")
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise CheckpointError(f"{path} is not readable JSON: {exc}") from None
