"""What a data set holds (twin.datagen.stats): counts, classes, the integrity check first."""

from __future__ import annotations

import shutil

import chess
import numpy as np
import pytest

from twin.datagen import shards
from twin.datagen.errors import DatasetError
from twin.datagen.reader import SyntheticDataset
from twin.datagen.stats import CLASS_NAMES, dataset_stats, format_stats

pytestmark = pytest.mark.slow


def test_counts_agree_with_the_positions(labelled):
    stats = dataset_stats(labelled)
    with SyntheticDataset(labelled) as ds:
        boards = [chess.Board(p.fen) for p in ds.manifest.positions]
        splits = ds.manifest.split_counts()
    assert stats["stored"] == stats["samples"] == 6 and stats["image"] == "960x540 jpeg"
    assert stats["splits"] == {k: v for k, v in splits.items() if v}
    white_pawns = sum(len(b.pieces(chess.PAWN, chess.WHITE)) for b in boards)
    assert stats["classes"]["all"]["P"] == white_pawns
    assert stats["classes"]["all"]["empty"] == sum(64 - len(b.piece_map()) for b in boards)
    e2 = np.array(stats["squares"]["P"])[8 - 2, 4]  # rank 2 is row 6 when rank 8 is first
    assert e2 == sum(b.piece_at(chess.E2) == chess.Piece(chess.PAWN, chess.WHITE) for b in boards)
    assert set(CLASS_NAMES) == set(stats["classes"]["all"]) and len(CLASS_NAMES) == 13
    assert sum(stats["views"].values()) == 6 and 0 < stats["visibility"]["mean"] <= 1
    text = format_stats(stats)
    assert "6 of 6 samples stored (3/3 shards, complete)" in text
    assert "integrity: 3 shards match their manifest records (size and sample count" in text


def test_a_damaged_shard_stops_the_stats(small_set, tmp_path):
    folder = tmp_path / "set"
    shutil.copytree(small_set, folder)
    (folder / shards.shard_name(1)).write_bytes(b"")
    with pytest.raises(DatasetError, match=r"damaged shard .*shard_00001\.h5: it is 0 bytes"):
        dataset_stats(folder)
    (folder / shards.shard_name(1)).unlink()  # a missing shard is an incomplete set, not damage
    stats = dataset_stats(folder, verify=True)
    assert stats["stored"] == 2 and not stats["complete"] and stats["shards"] == [1, 2]
    assert stats["integrity"]["checked"] == "sha256"
    assert "INCOMPLETE" in format_stats(stats)
