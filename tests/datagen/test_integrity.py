"""The shards' records and checks (twin.datagen.integrity): size, rows, SHA-256."""

from __future__ import annotations

import hashlib
import json
import shutil

import pytest

from twin.datagen import shards
from twin.datagen.integrity import check_shard, damaged_message, shard_record
from twin.datagen.manifest import read_manifest

pytestmark = pytest.mark.slow


def test_records_are_what_the_files_hold(small_set):
    manifest = read_manifest(small_set)
    for entry in manifest.shards():
        path = small_set / entry["file"]
        data = path.read_bytes()
        assert entry["sha256"] == hashlib.sha256(data).hexdigest()
        assert entry["bytes"] == len(data) and entry["samples"] == entry["stop"] - entry["start"]
        assert shard_record(path, entry["samples"]) == {k: entry[k] for k in
                                                         ("samples", "bytes", "sha256")}
        assert check_shard(path, entry, full=True) is None
        assert check_shard(path, entry, full=False) is None


def test_each_kind_of_damage_is_found(small_set, tmp_path):
    folder = tmp_path / "set"
    shutil.copytree(small_set, folder)
    entry = read_manifest(folder).shards()[1]
    path = folder / entry["file"]
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0x01  # one flipped bit: only the hash sees it
    path.write_bytes(bytes(data))
    assert "SHA-256" in check_shard(path, entry, full=True)
    assert check_shard(path, entry, full=False) is None
    path.write_bytes(bytes(data[:1000]))
    assert check_shard(path, entry, full=False) == f"is 1000 bytes, the manifest says {entry['bytes']}"
    # No record (an older manifest): only whether h5py reads it and its range and rows.
    bare = {"file": entry["file"], "start": entry["start"], "stop": entry["stop"]}
    assert "cannot be read" in check_shard(path, bare, full=True)
    sound = small_set / entry["file"]
    assert check_shard(sound, bare, full=True) is None
    assert "manifest says 0..2" in check_shard(sound, dict(bare, start=0, stop=2), full=False)


def test_damage_is_reported_in_one_line(tmp_path):
    one = damaged_message(tmp_path, [("shard_00001.h5", "is 3 bytes, the manifest says 9")])
    assert one.count("\n") == 0 and str(tmp_path / "shard_00001.h5") in one
    assert "--resume" in one and "is 3 bytes" in one
    two = damaged_message(tmp_path, [("a.h5", "x"), ("b.h5", "y"), ("c.h5", "z")])
    assert "a.h5" in two and "2 more damaged shards" in two
    json.dumps(two)  # plain text
    assert shards.shard_name(1) == "shard_00001.h5"
