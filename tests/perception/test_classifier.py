"""Reading checkpoints (twin.perception.classifier): a checkpoint that training saved loads and
classifies as its model does; a flipped byte, a truncated file, broken JSON, another format
version or weights of another architecture are refused with CheckpointError."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from twin.perception.classifier import (FORMAT_VERSION, META_FILE, MODEL_FILE, Classifier,
                                        load_checkpoint, read_meta)
from twin.perception.errors import CheckpointError
from twin.perception.network_input import prepare_crops, to_input
from twin.perception.networks import build_network
from twin.train import models
from twin.train.checkpoint import save_checkpoint

META = {"task": "occupancy", "arch": "small_cnn", "input_hw": [32, 32]}


@pytest.fixture
def tiny(tmp_path):
    torch.manual_seed(0)
    model = build_network("small_cnn", 2).eval()
    return save_checkpoint(tmp_path / "ck", model, META), model


def test_a_saved_checkpoint_loads_and_classifies_as_its_model(tiny):
    folder, model = tiny
    meta = read_meta(folder)
    assert meta["version"] == FORMAT_VERSION and meta["classes"] == ["empty", "occupied"]
    loaded, _ = load_checkpoint(folder)
    for a, b in zip(model.state_dict().values(), loaded.state_dict().values()):
        assert torch.equal(a, b)
    crops = np.random.default_rng(1).integers(0, 256, (3, 100, 100, 3), dtype=np.uint8)
    clf = Classifier(folder, device="cpu")
    assert clf.task == "occupancy" and clf.input_hw == (32, 32) and clf.classes == ("empty", "occupied")
    with torch.inference_mode():
        expected = torch.softmax(model(to_input(prepare_crops(crops, (32, 32)))), 1).numpy()
    np.testing.assert_allclose(clf.predict_proba(crops), expected, atol=1e-6)
    assert clf.predict_proba(crops[:0]).shape == (0, 2)


def test_a_flipped_byte_in_the_weights_is_refused(tiny):
    folder, _ = tiny
    weights = folder / MODEL_FILE
    data = bytearray(weights.read_bytes())
    data[len(data) // 2] ^= 0x01
    weights.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="corrupt"):
        load_checkpoint(folder)


def test_another_format_version_is_refused(tiny):
    folder, _ = tiny
    meta = json.loads((folder / META_FILE).read_text())
    meta["version"] = FORMAT_VERSION + 1
    (folder / META_FILE).write_text(json.dumps(meta))
    with pytest.raises(CheckpointError, match=f"format version {FORMAT_VERSION + 1}"):
        Classifier(folder, device="cpu")


def test_weights_of_another_architecture_are_refused(tiny):
    folder, _ = tiny
    meta = json.loads((folder / META_FILE).read_text())
    meta["arch"] = "mobilenet_v3_small"
    (folder / META_FILE).write_text(json.dumps(meta))
    with pytest.raises(CheckpointError, match="does not fit a mobilenet_v3_small model"):
        load_checkpoint(folder)


def test_corrupt_or_missing_checkpoints_are_named(tmp_path):
    model = models.build_model("resnet18", 2)
    folder = save_checkpoint(tmp_path / "ck", model, {"task": "occupancy", "arch": "resnet18",
                                                       "input_hw": [32, 32]})
    load_checkpoint(folder)
    with pytest.raises(CheckpointError, match="is not a checkpoint"):
        load_checkpoint(tmp_path / "nowhere")
    weights = folder / "model.pt"
    weights.write_bytes(weights.read_bytes()[:1000])
    with pytest.raises(CheckpointError, match="corrupt"):
        load_checkpoint(folder)
    (folder / "model.json").write_text("{broken")
    with pytest.raises(CheckpointError, match="JSON"):
        load_checkpoint(folder)
