"""Fine-tuning on a (partial) simulated piece-square set (twin.train.finetune): the protocol's
split reaches the trainer, both phases run, the best checkpoint is scored on test, S and G; the
output folder is checked before anything is read."""

from __future__ import annotations

import json

import pytest

from twin.core import piece_square_protocol as protocol
from twin.errors import OutputError
from twin.perception.classifier import read_meta
from twin.perception.photo_set import PhotoSet
from twin.train.finetune import finetune, for_task, photo_arrays

pytestmark = pytest.mark.slow


def test_finetune_runs_the_protocol_and_scores_test_s_and_g(finetune_sets, tmp_path):
    ps, game, base = finetune_sets
    r = finetune(ps, base, tmp_path / "ft", key_squares="4x4", train_set="d+rr", epochs=(1, 2),
                 game=game, progress=False)
    photos = PhotoSet(ps)
    split = protocol.finetune_split("4x4", "d+rr")
    expected_train = photos.available(for_task(split.train, "piece"))
    assert r["sizes"]["train"] == len(expected_train) > 0
    assert all(s.square in protocol.key_squares("4x4") for s in expected_train)
    assert r["sizes"]["test"] == len(photos.available(for_task(split.test, "piece")))
    assert r["sizes"]["S"] == 4 * sum(1 for s in photos.available(protocol.subset_d())
                                      if s.piece is not None)
    assert 0 < r["sizes"]["G"] and 0.0 <= r["G"]["accuracy"] <= 1.0
    assert [h["phase"] for h in r["history"]] == ["head", "all", "all"]
    assert r["test_before"]["n"] == r["sizes"]["test"]
    saved = json.loads((tmp_path / "ft" / "results.json").read_text())
    assert saved["S"]["n"] == r["sizes"]["S"]
    assert (tmp_path / "ft" / "confusion_S.png").is_file()
    meta = read_meta(tmp_path / "ft" / "best")
    assert meta["input_hw"] == [64, 32] and meta["training"]["base"] == str(base)


def test_for_task_keeps_occupied_squares_for_the_piece_task():
    subs = protocol.finetune_split("3x3", "d").train
    pieces = for_task(subs, "piece")
    assert for_task(subs, "occupancy") == list(subs)
    assert pieces == [s for s in subs if s.piece is not None] and 0 < len(pieces) <= len(subs)


def test_photo_arrays_are_labelled_in_the_tasks_class_order(finetune_sets):
    from twin.perception.tasks import get_task

    ps, _, _ = finetune_sets
    photos = PhotoSet(ps)
    subs = photos.available(for_task(protocol.subset_d(), "piece"))
    arrays = photo_arrays(photos, subs, "piece", (64, 32))
    assert arrays.x.shape == (len(subs), 64, 32, 3) and (arrays.sample == -1).all()
    classes = get_task("piece").classes
    assert [classes[y] for y in arrays.y] == [s.piece.symbol() for s in subs]
    assert arrays.square.tolist() == [s.square for s in subs]


def test_an_unwritable_output_folder_is_refused_before_the_base_is_read(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="not a writable folder"):
        finetune(tmp_path / "none", tmp_path / "nobase", tmp_path / "file" / "ft", progress=False)
