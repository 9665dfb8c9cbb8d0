"""chesscog's layout (twin.datagen.export), through ``datagen export`` and directly."""

from __future__ import annotations

import json

import chess
import cv2
import numpy as np
import pytest

from twin.cli import main
from twin.datagen.errors import DatasetDirError
from twin.datagen.export import chesscog_label, export_chesscog
from twin.datagen.reader import SyntheticDataset

pytestmark = pytest.mark.slow


def test_export_writes_every_sample(labelled, tmp_path):
    export = tmp_path / "chesscog"
    assert main(["datagen", "export", str(labelled), "--out", str(export),
                 "--format", "chesscog"]) == 0
    jsons = sorted(export.rglob("*.json"))
    assert len(jsons) == 6 and len(list(export.rglob("*.png"))) == 6
    label = json.loads(jsons[0].read_text())
    assert {"fen", "white_turn", "corners", "pieces"} <= set(label)
    with SyntheticDataset(labelled) as ds:
        sample = ds.sample(label["twin"]["index"])
        assert label["fen"] == sample.board.board_fen()
        assert len(label["pieces"]) == int(np.sum(sample.occupancy()))
        image = cv2.imread(str(jsons[0].with_suffix(".png")))
        assert np.array_equal(image, sample.image(bgr=True))


def test_labels_and_refusals(labelled, tmp_path):
    with SyntheticDataset(labelled) as ds:
        sample = ds.sample(1)
    label = chesscog_label(sample)
    assert label["twin"]["corner_order"] == ["a1", "h1", "h8", "a8"]
    assert np.allclose(label["corners"], np.asarray(sample.corners_px), atol=1e-3)
    board = chess.Board(sample.fen)
    assert {p["square"]: p["piece"] for p in label["pieces"]} == \
        {chess.square_name(s): p.symbol() for s, p in board.piece_map().items()}
    assert label["white_turn"] == (board.turn == chess.WHITE)
    json.dumps(label)
    full = tmp_path / "full"
    full.mkdir()
    (full / "keep.txt").write_text("keep")
    with pytest.raises(DatasetDirError, match="not an empty folder"):
        export_chesscog(labelled, full)
    assert [p.name for p in full.iterdir()] == ["keep.txt"]
