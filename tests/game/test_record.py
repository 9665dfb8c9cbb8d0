"""The game's folder (twin.game.record): a resumed game must be the same game."""

import pytest

from twin.game.errors import GameError
from twin.game.loop import GameSettings
from twin.game.record import GameRecord


def test_a_game_resumes_only_with_its_own_settings(tmp_path):
    settings = GameSettings(seed=3, depth=12, capture_size=(960, 540)).record_dict()
    GameRecord(tmp_path, settings)
    assert GameRecord(tmp_path, dict(settings), resume=True).records == []  # tuples as saved
    for key, other in (("depth", 20), ("human_elo", 2000), ("belief", "truth"),
                       ("models", "/elsewhere"), ("capture_size", (1920, 1080))):
        with pytest.raises(GameError, match=f"started with {key}="):
            GameRecord(tmp_path, {**settings, key: other}, resume=True)
