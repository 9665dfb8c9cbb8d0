"""Exporting classifiers as a models folder with its card (twin.train.export, twin models)."""

from __future__ import annotations

import json

import pytest
import torch

from twin.cli import main
from twin.files import sha256_file
from twin.perception.classifier import load_checkpoint
from twin.perception.networks import build_network
from twin.perception.shipped import read_card
from twin.train.checkpoint import save_checkpoint
from twin.train.export import export_models


def _runs(root, seed=0):
    torch.manual_seed(seed)
    for task, classes, hw in (("occupancy", 2, [32, 32]), ("piece", 12, [64, 32])):
        save_checkpoint(root / task / "best", build_network("small_cnn", classes).eval(),
                        {"task": task, "arch": "small_cnn", "input_hw": hw,
                         "training": {"epochs_head": 0, "epochs_all": 1, "lr_all": 1e-3,
                                      "pretrained": None}})
    return root


def test_export_writes_weights_their_hashes_and_a_card(tmp_path, tiny):
    out = tmp_path / "models"
    card = export_models(_runs(tmp_path / "runs"), out, data=tiny, split="train", max_boards=2,
                         notes=["first step"], progress=lambda line: None)
    assert read_card(out) == json.loads(json.dumps(card))
    for task, w in card["weights"].items():
        assert sha256_file(out / w["file"]) == w["sha256"]
        model, meta = load_checkpoint(out / task)  # the hash and the format check pass
        assert meta["weights_dtype"] == w["dtype"] == card["figures"]["weights"]
        assert next(model.parameters()).dtype == torch.float32  # cast back for inference
    figures = card["figures"]["by_weights"]
    assert set(figures) == {"float32", "float16"}
    for f in figures.values():
        assert f["boards"] == 2 and set(f["decoders"]) == {"argmax", "valid"}
        assert 0.0 <= f["decoders"]["valid"]["per_square_accuracy"] <= 1.0
    f16 = figures["float16"]["decoders"]
    f32 = figures["float32"]["decoders"]
    lost = any(f16[d]["wrong_squares"] > f32[d]["wrong_squares"] for d in f32)
    assert card["figures"]["weights"] == ("float32" if lost else "float16")
    assert card["data"]["positions"] == 10 and card["history"][-1]["notes"] == ["first step"]
    page = (out / "MODEL_CARD.md").read_text()
    assert card["weights"]["piece"]["sha256"] in page and "Apache-2.0" in page


def test_float16_weights_take_half_the_bytes(tmp_path):
    model = build_network("small_cnn", 12).eval()
    meta = {"task": "piece", "arch": "small_cnn", "input_hw": [64, 32]}
    full = save_checkpoint(tmp_path / "a", model, meta)
    half = save_checkpoint(tmp_path / "b", model, meta, weights_dtype="float16")
    ratio = (half / "model.pt").stat().st_size / (full / "model.pt").stat().st_size
    assert 0.45 < ratio < 0.6
    x = torch.rand(2, 3, 64, 32)
    a, b = load_checkpoint(full)[0](x), load_checkpoint(half)[0](x)
    assert torch.allclose(a, b, atol=2e-2)


def test_a_second_export_keeps_the_history_and_a_failed_one_keeps_the_folder(tmp_path, capsys):
    out = tmp_path / "models"
    assert main(["models", "export", "--runs", str(_runs(tmp_path / "r1")), "--out", str(out),
                 "--note", "one"]) == 0
    first = read_card(out)
    assert first["figures"]["weights"] == "float32"  # nothing measured: float32 kept
    assert main(["models", "export", "--runs", str(_runs(tmp_path / "r2", seed=1)),
                 "--out", str(out), "--note", "two"]) == 0
    second = read_card(out)
    assert [step["notes"] for step in second["history"]] == [["one"], ["two"]]
    assert second["weights"]["piece"]["sha256"] != first["weights"]["piece"]["sha256"]
    before = {p.name: p.read_bytes() for p in (out / "piece").iterdir()}
    (tmp_path / "r3" / "occupancy").mkdir(parents=True)
    capsys.readouterr()
    assert main(["models", "export", "--runs", str(tmp_path / "r3"), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("twin: error: ") and "no occupancy checkpoint" in err
    assert {p.name: p.read_bytes() for p in (out / "piece").iterdir()} == before


def test_models_info_checks_the_hashes(tmp_path, capsys):
    out = tmp_path / "models"
    export_models(_runs(tmp_path / "runs"), out, half=False, progress=lambda line: None)
    assert main(["models", "info", "--models", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["weights_ok"] is True
    with open(out / "piece" / "model.pt", "r+b") as f:
        f.write(b"x")
    assert main(["models", "info", "--models", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "piece/model.pt" in err[0] and "SHA-256" in err[0]


@pytest.mark.parametrize("args, message", [
    (["--runs", "/nonexistent", "--out", "x"], "--runs /nonexistent: no such folder"),
    (["--runs", ".", "--out", "x", "--data", "/nonexistent"], "is no twin datagen folder"),
    (["--runs", ".", "--out", "x", "--max-boards", "0"], "--max-boards must be at least 1"),
])
def test_export_bad_options_give_one_line(capsys, args, message):
    assert main(["models", "export", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("twin: error: ") and message in err and len(err.strip().splitlines()) == 1
