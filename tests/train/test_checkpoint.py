"""Writing checkpoints (twin.train.checkpoint): model.pt, then model.json with its SHA-256, both
atomic; a save that fails leaves the previous checkpoint whole and no temporary file."""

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
