"""Fine-tuning on a (partial) simulated piece-square set: the protocol's split reaches the
trainer, both phases run, the best checkpoint is scored on test, S and G; the command's errors.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from twin.cli import main
from twin.core import piece_square_protocol as protocol
from twin.datagen.real_set import render_game_set, render_piece_square
from twin.perception.photo_set import PhotoSet
from twin.perception.classifier import read_meta
from twin.train import models
from twin.train.checkpoint import save_checkpoint
from twin.train.finetune import finetune, for_task

pytestmark = pytest.mark.slow

PHOTOS = "img_C0_R0_r0.png,img_C1_R0_r0.png,img_C0_R0_r1.png"
PGN = '[Event "t"]\n[Result "*"]\n\n1. e4 e5 2. Nf3 *\n'


@pytest.fixture(scope="module")
def sets(tmp_path_factory) -> tuple[Path, Path, Path]:
    root = tmp_path_factory.mktemp("finetune")
    render_piece_square(root / "ps", width=640, height=360, images=PHOTOS, progress=False)
    (root / "g.pgn").write_text(PGN)
    render_game_set(root / "g", root / "g.pgn", [1], width=640, height=360, progress=False)
    base = save_checkpoint(root / "base", models.build_model("small_cnn", 12),
                           {"task": "piece", "arch": "small_cnn", "input_hw": [64, 32]})
    return root / "ps", root / "g", base


def test_finetune_runs_the_protocol_and_scores_test_s_and_g(sets, tmp_path):
    ps, game, base = sets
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


def test_finetune_command_and_its_errors(sets, tmp_path, capsys):
    ps, game, base = sets
    assert main(["finetune", "--data", str(ps), "--base", str(base), "--key-squares", "3x3",
                 "--train-set", "d", "--epochs", "1+1", "--out", str(tmp_path / "a"),
                 "--no-progress", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["key_squares"] == "3x3" and out["epochs"] == [1, 1]
    assert main(["finetune", "--data", str(ps), "--base", str(tmp_path / "nothing"),
                 "--epochs", "1+1", "--out", str(tmp_path / "b")]) == 2
    assert "not a checkpoint" in capsys.readouterr().err
    assert main(["finetune", "--data", str(ps), "--base", str(base), "--epochs", "1+1",
                 "--key-squares", "5x5", "--out", str(tmp_path / "c")]) == 2
    assert "5x5" in capsys.readouterr().err
