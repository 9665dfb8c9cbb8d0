"""The manifest (twin.datagen.manifest): round trip, shard records, older manifests, damage."""

from __future__ import annotations

import json

import pytest

from twin.datagen.errors import DatasetError
from twin.datagen.manifest import MANIFEST, Manifest, read_manifest
from twin.datagen.positions import Position
from twin.datagen.settings import GenerationConfig

CFG = GenerationConfig(positions=5, seed=1, width=64, height=48, shard_size=2)
POSITIONS = [Position("8/8/8/8/8/8/4k3/4K3 w - - 0 1", s) for s in
             ("train", "train", "val", "test", "train")]


def test_round_trip_with_records(tmp_path):
    manifest = Manifest(CFG, POSITIONS)
    manifest.records["shard_00001.h5"] = {"samples": 2, "bytes": 10, "sha256": "ab" * 32}
    manifest.write(tmp_path)
    values = json.loads((tmp_path / MANIFEST).read_text())
    assert values["splits"] == {"train": 3, "val": 1, "test": 1}
    assert [s["file"] for s in values["shards"]] == ["shard_00000.h5", "shard_00001.h5",
                                                     "shard_00002.h5"]
    assert values["shards"][1] == {"file": "shard_00001.h5", "start": 2, "stop": 4, "samples": 2,
                                   "bytes": 10, "sha256": "ab" * 32}
    assert "sha256" not in values["shards"][0]
    back = read_manifest(tmp_path)
    assert back.config == CFG and back.positions == POSITIONS and back.records == manifest.records
    assert back.unverifiable(["shard_00000.h5", "shard_00001.h5"]) == ["shard_00000.h5"]


def test_an_older_manifest_without_records_still_reads(tmp_path):
    Manifest(CFG, POSITIONS, complete=True).write(tmp_path)
    values = json.loads((tmp_path / MANIFEST).read_text())
    assert all(set(s) == {"file", "start", "stop"} for s in values["shards"])
    back = read_manifest(tmp_path)
    assert back.complete and back.records == {}
    assert back.unverifiable(["shard_00002.h5"]) == ["shard_00002.h5"]


@pytest.mark.parametrize("text, needle", [
    (None, "has no manifest.json"),
    ("{not json", "cannot read"),
    ('{"format": "other"}', "is not a chess-twin-datagen manifest"),
    ('{"format": "chess-twin-datagen", "format_version": 99}', "newer format"),
    ('{"format": "chess-twin-datagen", "format_version": 1}', "is damaged"),
])
def test_unreadable_manifests(tmp_path, text, needle):
    if text is not None:
        (tmp_path / MANIFEST).write_text(text)
    with pytest.raises(DatasetError, match=needle):
        read_manifest(tmp_path)
