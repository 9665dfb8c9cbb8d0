"""Tests of twin.robot.position_check: the robot plays only from positions a game can reach."""

from __future__ import annotations

import subprocess
import sys

import chess
import pytest

from twin.errors import TwinError
from twin.robot.errors import UnreachablePositionError
from twin.robot.position_check import require_reachable, status_flags, status_problems

#: (FEN, the status flag python-chess sets, a word the message must hold)
UNREACHABLE = [
    ("4k3/8/8/8/8/8/8/K3K3 w - - 0 1", "TOO_MANY_KINGS", "White has 2 kings"),
    ("4k3/8/8/8/8/8/4r3/4K3 b - - 0 1", "OPPOSITE_CHECK", "not to move is in check"),
    ("4k2P/8/8/8/8/8/8/4K3 w - - 0 1", "PAWNS_ON_BACKRANK", "last rank"),
    ("8/8/8/8/8/8/8/4K3 w - - 0 1", "MISSING_KING", "Black has no king"),
    ("4k3/8/8/8/8/8/8/4K3 w K - 0 1", "INVALID_CASTLING_RIGHTS", "castling"),
]


@pytest.mark.parametrize("fen, flag, words", UNREACHABLE)
def test_a_position_no_game_reaches_is_refused_naming_its_flags(fen: str, flag: str,
                                                                words: str) -> None:
    board = chess.Board(fen)
    assert flag in status_flags(board)
    with pytest.raises(UnreachablePositionError) as caught:
        require_reachable(board)
    message = str(caught.value)
    assert isinstance(caught.value, TwinError) and "\n" not in message
    assert flag in message and words in message and board.fen() in message
    assert len(status_problems(board)) == len(status_flags(board))


@pytest.mark.parametrize("fen", [
    chess.STARTING_FEN,
    "8/1P3k2/8/8/8/8/5K2/8 w - - 0 1",  # a promotion to come
    "r3k2r/8/8/8/8/8/8/R3K2R w KQkq - 0 1",
    "rnbqkbnr/ppp1p1pp/8/3pPp2/8/8/PPPP1PPP/RNBQKBNR w KQkq f6 0 3",  # en passant possible
])
def test_positions_of_games_are_accepted(fen: str) -> None:
    board = chess.Board(fen)
    assert status_flags(board) == [] and status_problems(board) == []
    require_reachable(board)  # no error


def test_several_flags_are_all_named() -> None:
    board = chess.Board("8/8/8/8/8/8/8/8 w - - 0 1")
    with pytest.raises(UnreachablePositionError, match=r"EMPTY_BOARD\|MISSING_KING"):
        require_reachable(board)


def test_the_check_loads_no_simulator() -> None:
    code = ("import sys, twin.robot.position_check, twin.robot.errors; "
            "print(sorted(m for m in ('mujoco', 'cv2', 'trimesh', 'torch') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
