"""What the game's tests share: the installed Stockfish, or a skip that says why."""

import pytest

from twin.game.engine import find_engine
from twin.game.errors import EngineError


@pytest.fixture(scope="session")
def stockfish_path():
    """The Stockfish binary (``find_engine``); without one the test is skipped with the reason."""
    try:
        return find_engine()
    except EngineError as error:
        pytest.skip(f"no Stockfish here ({error}); CI installs Debian's stockfish")
