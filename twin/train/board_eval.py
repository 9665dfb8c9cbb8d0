"""Whole boards read from a data set split: per-square accuracy and boards without error.

The score of a models folder as a user meets it: each stored image read by
:class:`twin.perception.recognize.Recognizer` from its labelled corners (the true board pose
through the true camera), with each decoder. The benchmark (``benchmarks/recognition.py``) adds
timings and the hidden pieces; the model card (:mod:`twin.train.export`) records these figures.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Callable, Sequence

import chess

__all__ = ["score_boards"]


def score_boards(models: str | os.PathLike, data: str | os.PathLike, *, split: str = "test",
                 max_boards: int | None = None, decoders: Sequence[str] = ("argmax", "valid"),
                 device: str = "cpu", progress: Callable[[str], None] | None = None) -> dict:
    """Read every board of a split with each decoder.

    Returns:
        ``{"split", "boards", "decoders": {name: {"per_square_accuracy",
        "boards_without_error", "wrong_squares"}}}``.
    """
    from twin.datagen.reader import SyntheticDataset
    from twin.perception.recognize import Recognizer

    base = Recognizer(models, device=device)
    readers = {}
    for name in decoders:  # one pair of classifiers, read with each decoder
        readers[name] = copy.copy(base)
        readers[name].decode = name
    wrong = {name: 0 for name in decoders}
    clean = {name: 0 for name in decoders}
    with SyntheticDataset(data, split=split) as ds:
        n = len(ds) if max_boards is None else min(len(ds), max_boards)
        for i in range(n):
            sample = ds[i]
            image, geometry = sample.image(), sample.geometry()
            truth = chess.Board(sample.fen)
            for name, reader in readers.items():
                got = reader.read(image, geometry, turn=sample.white_to_move).recognition.board()
                errors = sum(truth.piece_at(sq) != got.piece_at(sq) for sq in chess.SQUARES)
                wrong[name] += errors
                clean[name] += errors == 0
            if progress is not None and (i + 1) % 50 == 0:
                progress(f"  {i + 1}/{n} boards read")
    return {"split": split, "boards": n, "decoders": {
        name: {"per_square_accuracy": 1 - wrong[name] / max(1, 64 * n),
               "boards_without_error": clean[name] / max(1, n),
               "wrong_squares": wrong[name]} for name in decoders}}
