"""The classifiers shipped with the package (twin.perception.shipped): they load, their card
matches their bytes; a user's folder takes their place. (Reading a game's capture:
tests/game/test_sight.py.)"""

from __future__ import annotations

import chess
import pytest

from twin.files import sha256_file
from twin.perception import shipped
from twin.perception.errors import CheckpointError
from twin.perception.recognize import Recognizer


def test_the_shipped_weights_match_their_card():
    folder = shipped.shipped_models()
    card = shipped.read_card()
    assert card["format"] == "chess-twin-model-card" and "Apache-2.0" in card["licence"]
    for task in shipped.TASKS:
        w = card["weights"][task]
        assert sha256_file(folder / w["file"]) == w["sha256"]
        assert (folder / w["file"]).stat().st_size == w["bytes"] < 5_000_000  # a few MB
    assert card["figures"]["by_weights"], "the card records figures measured on a data set"
    rec = Recognizer(folder, device="cpu")
    assert rec.occupancy.task == "occupancy" and rec.piece.task == "piece"


def test_resolve_models_prefers_the_users_folder(tmp_path):
    assert shipped.resolve_models(None) == shipped.SHIPPED_DIR
    assert shipped.resolve_models(tmp_path) == tmp_path
    with pytest.raises(CheckpointError, match="models folder not found"):
        shipped.resolve_models(tmp_path / "none")


def test_an_install_without_weights_says_so(tmp_path, monkeypatch):
    monkeypatch.setattr(shipped, "SHIPPED_DIR", tmp_path)
    with pytest.raises(CheckpointError, match="no shipped occupancy or piece weights.*--models"):
        shipped.resolve_models(None)
