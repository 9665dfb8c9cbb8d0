"""Writing checkpoints (twin.train.checkpoint): model.pt, then model.json with its SHA-256, both
atomic; a save that fails leaves the previous checkpoint whole and no temporary file; a trained
checkpoint reloads and predicts the same; weights changed after the save are refused by the hash."""

from __future__ import annotations

import json
import os

import pytest
import torch

from twin.files import sha256_file
from twin.perception.classifier import META_FILE, MODEL_FILE, load_checkpoint
from twin.perception.networks import build_network
from twin.train.checkpoint import save_checkpoint

META = {"task": "piece", "arch": "small_cnn", "input_hw": [64, 32], "metrics": {"val": 1.0}}


def test_save_writes_the_weights_and_their_hash(tmp_path):
    folder = save_checkpoint(tmp_path / "ck", build_network("small_cnn", 12), META)
    assert sorted(os.listdir(folder)) == [META_FILE, MODEL_FILE]
    text = (folder / META_FILE).read_text()
    meta = json.loads(text)
    assert meta["model_sha256"] == sha256_file(folder / MODEL_FILE)
    assert text == json.dumps(meta, indent=2, sort_keys=True) + "\n"
    assert meta["input_hw"] == [64, 32] and meta["crop_hw"] == [200, 100]
    assert meta["metrics"] == {"val": 1.0} and len(meta["classes"]) == 12
    load_checkpoint(folder)


def test_a_failed_save_leaves_the_previous_checkpoint(tmp_path, monkeypatch):
    folder = save_checkpoint(tmp_path / "ck", build_network("small_cnn", 12), META)
    before = {name: (folder / name).read_bytes() for name in (MODEL_FILE, META_FILE)}

    def full_disk(obj, f, *args, **kwargs):
        with open(f, "wb") as out:
            out.write(b"half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(torch, "save", full_disk)
    with pytest.raises(OSError, match="No space"):
        save_checkpoint(folder, build_network("small_cnn", 12), META)
    assert sorted(os.listdir(folder)) == [META_FILE, MODEL_FILE]
    assert {name: (folder / name).read_bytes() for name in before} == before


def test_checkpoint_reloads_and_predicts_the_same(tmp_path, toy_arrays):
    import numpy as np

    from twin.perception.classifier import Classifier, read_meta
    from twin.perception.network_input import prepare_crops
    from twin.train.data import ArrayChunks, CropArrays
    from twin.train.evaluate import predict_logits
    from twin.train.trainer import TrainConfig, Trainer

    data = toy_arrays(3, (100, 100), 2)
    cfg = TrainConfig(task="occupancy", arch="mobilenet_v3_small", epochs_all=1, batch_size=6,
                      input_hw_fixed=[64, 64])
    trainer = Trainer(cfg, tmp_path / "run", ArrayChunks(CropArrays(
        prepare_crops(data.x, (64, 64)), data.y, data.sample, data.square)), None, progress=False)
    trainer.run()
    clf = Classifier(tmp_path / "run" / "last", device="cpu")
    assert clf.task == "occupancy" and clf.input_hw == (64, 64)
    expected = torch.softmax(predict_logits(trainer.model, CropArrays(
        prepare_crops(data.x, (64, 64)), data.y, data.sample, data.square)), 1).numpy()
    np.testing.assert_allclose(clf.predict_proba(data.x), expected, atol=1e-5)
    meta = read_meta(tmp_path / "run" / "last")
    assert meta["arch"] == "mobilenet_v3_small" and meta["crop_geometry"]["square_px"] == 50
    assert meta["normalization"]["mean"][0] == pytest.approx(0.485)


def test_changed_weights_are_refused_by_their_hash(tmp_path):
    from twin.perception.errors import CheckpointError

    folder = save_checkpoint(tmp_path / "ck", build_network("small_cnn", 2),
                             {**META, "task": "occupancy"})
    weights = folder / MODEL_FILE
    data = bytearray(weights.read_bytes())
    data[-10] ^= 0xFF
    weights.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="SHA-256 differs"):
        load_checkpoint(folder)
