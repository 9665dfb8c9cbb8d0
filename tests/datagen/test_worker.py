"""A generator worker (twin.datagen.worker): whole shards, the same bytes in any process, and
the record that goes into the manifest."""

from __future__ import annotations

import json
import pickle
import threading

import pytest

from twin.datagen import shards
from twin.datagen.manifest import read_manifest
from twin.datagen.worker import ShardMaker, _picklable
from twin.files import sha256_file

pytestmark = pytest.mark.slow


def test_a_shard_made_here_is_the_one_a_worker_process_made(small_set, tmp_path):
    manifest = read_manifest(small_set)
    maker = ShardMaker(json.dumps(manifest.config.to_dict()),
                       [(p.fen, p.split) for p in manifest.positions], str(tmp_path))
    counted = []
    try:
        info = maker.make(1, on_sample=lambda: counted.append(1))
    finally:
        maker.close()
    path = tmp_path / shards.shard_name(1)
    assert path.read_bytes() == (small_set / shards.shard_name(1)).read_bytes()
    assert len(counted) == 2 and info["shard"] == 1 and info["samples"] == 2
    assert info["sha256"] == sha256_file(path) == manifest.records[shards.shard_name(1)]["sha256"]
    assert info["bytes"] == path.stat().st_size and info["seconds"] > 0
    assert not list(tmp_path.glob(".shard_*"))  # no temporary file left


def test_errors_cross_the_process_boundary():
    plain = ValueError("bad")
    assert _picklable(plain) is plain

    class Local(Exception):  # a class pickle cannot find by name
        pass

    wrapped = _picklable(Local(threading.Lock()))
    assert isinstance(wrapped, RuntimeError) and "Local" in str(wrapped)
    pickle.dumps(wrapped)
