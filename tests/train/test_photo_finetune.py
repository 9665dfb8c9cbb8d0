"""Tests of twin.train.photo_finetune: ``twin finetune --photos`` on labelled photos.

The "photos" are renders of the twin's ready view saved as PNG with chesscog-style labels (the
fen, the four corners unordered), small, so that a fine-tuning epoch takes seconds.
"""

from __future__ import annotations

import json

import chess
import numpy as np
import pytest

from twin.perception.errors import PhotoSetError, TrainingDataError
from twin.train.photo_finetune import (photo_crop_arrays, read_labelled_photos, sort_corners,
                                       split_photos)


def _fen(folder, name: str) -> str:
    return json.loads((folder / f"{name}.json").read_text())["fen"]


def test_corners_are_sorted_as_chesscog_sorts_them():
    # a1, h1, h8, a8 of a board seen from White's side: a1 bottom left in the image.
    a1, h1, h8, a8 = (100, 900), (1800, 910), (1500, 200), (400, 190)
    shuffled = [h8, a1, a8, h1]
    assert sort_corners(shuffled).tolist() == [list(a1), list(h1), list(h8), list(a8)]
    # Seen from Black's side, a1 is the image's top right, h1 its top left, h8 bottom left.
    assert sort_corners(shuffled, white_side=False).tolist() == [list(h8), list(a8), list(a1),
                                                                 list(h1)]


def test_labels_are_read_and_bad_ones_named(photos, tmp_path):
    got = read_labelled_photos(photos)
    assert [p.name for p in got] == ["photo0", "photo1", "photo2"]
    assert got[1].board == chess.BaseBoard(_fen(photos, "photo1").split()[0])
    (tmp_path / "lone.png").write_bytes((photos / "photo0.png").read_bytes())
    with pytest.raises(PhotoSetError, match="lone.png: no label lone.json"):
        read_labelled_photos(tmp_path)
    (tmp_path / "lone.json").write_text(json.dumps({"fen": _fen(photos, "photo0"), "corners": [[0, 0]]}))
    with pytest.raises(PhotoSetError, match="corners must be four"):
        read_labelled_photos(tmp_path)
    with pytest.raises(PhotoSetError, match="no such folder"):
        read_labelled_photos(tmp_path / "missing")


def test_the_split_holds_photos_out_and_refuses_too_few(photos):
    listed = read_labelled_photos(photos)
    train, held = split_photos(listed, None, seed=0)
    assert len(held) == 1 and len(train) == 2
    assert not {p.name for p in train} & {p.name for p in held}
    assert split_photos(listed, None, seed=0) == (train, held)  # the seed decides
    with pytest.raises(TrainingDataError, match="--holdout between 1 and 2"):
        split_photos(listed, 3, seed=0)


def test_the_crops_are_labelled_as_the_shipped_classifiers_read_them(photos):
    """The crops are cut as the recognizer cuts them: the shipped classifiers, trained on the
    twin's renders, read the rendered photos' crops with the photos' labels."""
    from twin.perception.classifier import load_checkpoint
    from twin.perception.recognize import find_checkpoint
    from twin.perception.shipped import shipped_models
    from twin.train.evaluate import evaluate

    listed = read_labelled_photos(photos)
    for task in ("occupancy", "piece"):
        model, meta = load_checkpoint(find_checkpoint(shipped_models(), task))
        arrays = photo_crop_arrays(listed, task, meta["classes"], tuple(meta["input_hw"]))
        pieces = sum(len(p.board.piece_map()) for p in listed)
        assert len(arrays) == (64 * len(listed) if task == "occupancy" else pieces)
        assert evaluate(model, arrays, tuple(meta["classes"]))["accuracy"] > 0.95


def test_finetune_photos_writes_a_models_folder_and_reads_the_held_out_before_and_after(
        photos, tmp_path):
    from twin.perception.recognize import Recognizer
    from twin.train.photo_finetune import finetune_photos

    out = tmp_path / "adapted"
    r = finetune_photos(photos, out, holdout=1, epochs=(0, 1), progress=False)
    assert r["held_out"] and not set(r["held_out"]) & set(r["train"])
    assert r["sizes"]["occupancy"] == {"train": 128, "held_out": 64}
    for when in ("before", "after"):
        for decode in ("argmax", "valid"):
            assert 0.0 <= r[when]["read"][decode]["boards"] <= 1.0
        assert r[when]["occupancy"]["n"] == 64
    assert json.loads((out / "results.json").read_text())["held_out"] == r["held_out"]
    Recognizer(out)  # OUT is a models folder: --models OUT
