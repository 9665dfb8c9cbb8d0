"""Shared fixtures: off-screen rendering through EGL, the development game records, a start scene."""

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

#: Why the tests that need the game records skip without them: which variable, and where from.
NO_RECORDS = ("set CHESS_TWIN_DATA to a folder holding fischer.pgn and adams.pgn (the game "
              "records of the paper: pgnmentor.com's Fischer.pgn and Adams.pgn; .ci/run sets it "
              "to ../shared/data)")
#: Games of fischer.pgn whose positions the chess-core tests replay.
FISCHER_GAMES = 20


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """The folder with fischer.pgn and adams.pgn, from $CHESS_TWIN_DATA (set by .ci/run)."""
    path = os.environ.get("CHESS_TWIN_DATA")
    if not path:
        pytest.skip(f"CHESS_TWIN_DATA is not set: {NO_RECORDS}")
    if not Path(path).is_dir():
        pytest.skip(f"CHESS_TWIN_DATA={path} is not a folder: {NO_RECORDS}")
    return Path(path)


@pytest.fixture(scope="session")
def fischer_positions(data_dir):
    """Every position of the first :data:`FISCHER_GAMES` games of fischer.pgn, game by game:
    the position before each move, then the final one (read with :func:`twin.core.pgn.iter_games`).
    """
    from twin.core.pgn import iter_games

    path = data_dir / "fischer.pgn"
    if not path.is_file():
        pytest.skip(f"no fischer.pgn in CHESS_TWIN_DATA={data_dir}: {NO_RECORDS}")
    games = []
    for number, game in enumerate(iter_games(path), start=1):
        board = game.board()
        positions = []
        for move in game.mainline_moves():
            positions.append(board.copy(stack=False))
            board.push(move)
        positions.append(board)
        games.append(positions)
        if number == FISCHER_GAMES:
            break
    return games


@pytest.fixture(scope="session")
def start_scene():
    """The start position, built once for the session (do not step it: copy its data)."""
    from twin.scenes.builder import build_scene

    return build_scene()
