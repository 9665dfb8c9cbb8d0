"""The photo names of the real sets (twin.datagen.real_names): --images selections and the game
set's positions."""

from __future__ import annotations

from pathlib import Path

import chess
import pytest

from twin.core import piece_square_protocol as protocol
from twin.core.pgn import PgnError
from twin.datagen.errors import RealSetError
from twin.datagen.real_names import game_image_name, game_positions, select_names

from datagen_sets import TINY_PGN



@pytest.fixture()
def tiny_pgn(tmp_path) -> Path:
    path = tmp_path / "tiny.pgn"
    path.write_text(TINY_PGN)
    return path


def test_select_names_takes_names_and_globs():
    names = protocol.all_image_names()
    assert select_names(names, None) == names
    picked = select_names(names, "img_C0_R0_r[01].png, img_C7_R3_r4.png")
    assert picked == ["img_C0_R0_r0.png", "img_C0_R0_r1.png", "img_C7_R3_r4.png"]
    assert len(select_names(names, ["img_C3_*"])) == 20
    with pytest.raises(RealSetError, match="img_C8_R0_r0.png"):
        select_names(names, "img_C8_R0_r0.png")
    with pytest.raises(RealSetError, match="matches no image"):
        select_names(names, "g1_*")
    with pytest.raises(RealSetError):
        select_names(names, " , ")


def test_game_positions_are_every_ply_of_the_chosen_games(tiny_pgn):
    positions = game_positions(tiny_pgn, [2, 1])
    assert list(positions) == [f"g2_p{p:03d}.png" for p in range(5)] + \
        [f"g1_p{p:03d}.png" for p in range(6)]
    board = chess.Board()
    assert positions["g1_p000.png"] == board.fen() == positions["g2_p000.png"]
    for ply, san in enumerate(["e4", "e5", "Nf3", "Nc6", "Bb5"], start=1):
        board.push_san(san)
        assert positions[f"g1_p{ply:03d}.png"] == board.fen()
    assert positions["g2_p004.png"] == "rnbqkbnr/ppp1pppp/8/8/2pP4/8/PP2PPPP/RNBQKBNR w KQkq - 0 3"


def test_missing_pgn_is_named(tmp_path):
    with pytest.raises(PgnError, match="not found: .*nope.pgn"):
        game_positions(tmp_path / "nope.pgn", [1])


def test_game_image_names_sort_by_ply_and_crowded_positions_are_refused(tmp_path):
    assert game_image_name(3, 7) == "g3_p007.png"
    assert sorted(game_image_name(1, p) for p in (10, 2, 100)) == \
        ["g1_p002.png", "g1_p010.png", "g1_p100.png"]
    crowded = tmp_path / "crowded.pgn"  # three white queens: more than the pool holds
    crowded.write_text('[Event "x"]\n[SetUp "1"]\n[FEN "QQQ5/5k2/8/3K4/8/8/8/8 w - - 0 1"]\n\n'
                       '1. Kd4 Kf6 *\n')
    with pytest.raises(PgnError, match="piece pool"):
        game_positions(crowded, [1])
