"""Shared fixtures: off-screen rendering through EGL and the development game records."""

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """The folder with fischer.pgn and adams.pgn, from $CHESS_TWIN_DATA (set by .ci/run)."""
    path = os.environ.get("CHESS_TWIN_DATA")
    if not path or not Path(path).is_dir():
        pytest.skip("CHESS_TWIN_DATA does not point to the game records")
    return Path(path)


@pytest.fixture(scope="session")
def start_scene():
    """The start position, built once for the session (do not step it: copy its data)."""
    from twin.scenes.builder import build_scene

    return build_scene()
