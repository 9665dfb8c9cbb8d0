"""Whole boards read from a data set split: per-square accuracy and boards without error.

The score of a models folder as a user meets it: each stored image read by
:class:`twin.perception.recognize.Recognizer` from its labelled corners (the true board pose
through the true camera), with each decoder (:func:`read_boards`). The benchmark
(``benchmarks/recognition.py``) reads through the same loop and adds its timings and the hidden
pieces; the model card (:mod:`twin.train.export`) records :func:`score_boards`' figures.
"""

from __future__ import annotations

import copy
import os
import time
from collections.abc import Callable, Iterator, Sequence

import chess

__all__ = ["read_boards", "score_boards"]


def read_boards(models: str | os.PathLike, data: str | os.PathLike, *, split: str = "test",
                max_boards: int | None = None, decoders: Sequence[str] = ("argmax", "valid"),
                device: str = "cpu") -> Iterator[tuple[int, int, object, chess.Board, dict]]:
    """Read every board of a split with each decoder (one pair of classifiers for all).

    Yields:
        ``(index, count, sample, truth, readings)``: the board's index among the ``count`` read,
        its stored sample, its true position, and for each decoder ``(reading, wall seconds,
        CPU seconds)`` of :meth:`~twin.perception.recognize.Recognizer.read`.
    """
    from twin.datagen.reader import SyntheticDataset
    from twin.perception.recognize import Recognizer

    base = Recognizer(models, device=device)
    readers = {}
    for name in decoders:
        readers[name] = copy.copy(base)
        readers[name].decode = name
    with SyntheticDataset(data, split=split) as ds:
        n = len(ds) if max_boards is None else min(len(ds), max_boards)
        for i in range(n):
            sample = ds[i]
            image, geometry = sample.image(), sample.geometry()
            readings = {}
            for name, reader in readers.items():
                t0, c0 = time.perf_counter(), time.process_time()
                reading = reader.read(image, geometry, turn=sample.white_to_move)
                readings[name] = (reading, time.perf_counter() - t0, time.process_time() - c0)
            yield i, n, sample, chess.Board(sample.fen), readings


def score_boards(models: str | os.PathLike, data: str | os.PathLike, *, split: str = "test",
                 max_boards: int | None = None, decoders: Sequence[str] = ("argmax", "valid"),
                 device: str = "cpu", progress: Callable[[str], None] | None = None) -> dict:
    """Read every board of a split with each decoder (:func:`read_boards`) and score them.

    Returns:
        ``{"split", "boards", "decoders": {name: {"per_square_accuracy",
        "boards_without_error", "wrong_squares"}}}``.
    """
    wrong = {name: 0 for name in decoders}
    clean = {name: 0 for name in decoders}
    n = 0
    for i, n, _, truth, readings in read_boards(models, data, split=split, max_boards=max_boards,
                                                decoders=decoders, device=device):
        for name, (reading, _, _) in readings.items():
            got = reading.recognition.board()
            errors = sum(truth.piece_at(sq) != got.piece_at(sq) for sq in chess.SQUARES)
            wrong[name] += errors
            clean[name] += errors == 0
        if progress is not None and (i + 1) % 50 == 0:
            progress(f"  {i + 1}/{n} boards read")
    return {"split": split, "boards": n, "decoders": {
        name: {"per_square_accuracy": 1 - wrong[name] / max(1, 64 * n),
               "boards_without_error": clean[name] / max(1, n),
               "wrong_squares": wrong[name]} for name in decoders}}
