"""Positions of a data set (twin.datagen.positions): PGN sampling, self-play, splits, the pool's
limits, bad input."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.datagen import positions as P
from twin.core.pgn import PgnError
from twin.datagen.errors import NotEnoughPositionsError

PGN = """[Event "A"]
[White "x"]
[Black "y"]
[Result "1-0"]

1. e4 e5 2. Nf3 Nc6 3. Bb5 a6 4. Ba4 Nf6 5. O-O Be7 1-0

[Event "B"]
[White "x"]
[Black "y"]
[Result "0-1"]

1. d4 d5 2. c4 e6 3. Nc3 Nf6 4. Bg5 Be7 5. e3 O-O 0-1

[Event "C"]
[White "x"]
[Black "y"]
[Result "*"]

1. e4 e5 2. Nf3 Nc6 3. d4 *
"""


@pytest.fixture()
def pgn(tmp_path):
    path = tmp_path / "games.pgn"
    path.write_text(PGN)
    return path


def test_pgn_positions_are_distinct_by_placement_and_side(pgn):
    found = P.pgn_positions(pgn)
    # 10 + 10 plies + 5 plies, + start; game C repeats game A's first 4 plies
    assert len(found) == 1 + 10 + 10 + 1
    keys = [P.position_key(chess.Board(fen)) for fen in found.values()]
    assert len(set(keys)) == len(keys) and list(found) == keys


def test_sampling_is_seeded_and_splits_are_disjoint(pgn):
    a = P.dataset_positions(20, seed=3, pgn=pgn)
    b = P.dataset_positions(20, seed=3, pgn=pgn)
    c = P.dataset_positions(20, seed=4, pgn=pgn)
    assert a == b and a != c
    assert len({p.fen for p in a}) == 20
    counts = {s: sum(p.split == s for p in a) for s in P.SPLITS}
    assert counts == {"train": 16, "val": 2, "test": 2}
    by_split = {s: {P.position_key(chess.Board(p.fen)) for p in a if p.split == s} for s in P.SPLITS}
    assert not (by_split["train"] & by_split["val"]) and not (by_split["train"] & by_split["test"])
    assert P.split_counts(5000) == (4000, 500, 500)


def test_too_few_positions(pgn):
    with pytest.raises(NotEnoughPositionsError, match="only 22"):
        P.dataset_positions(23, seed=0, pgn=pgn)
    with pytest.raises(NotEnoughPositionsError):
        P.dataset_positions(0, seed=0, pgn=pgn)


def test_bad_pgn_files(tmp_path):
    with pytest.raises(PgnError, match="not found"):
        P.pgn_positions(tmp_path / "missing.pgn")
    garbage = tmp_path / "garbage.pgn"
    garbage.write_text("this is not a game score\n")
    with pytest.raises(PgnError, match="no game"):
        P.pgn_positions(garbage)
    binary = tmp_path / "binary.pgn"
    binary.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(PgnError):
        P.pgn_positions(binary)
    with pytest.raises(PgnError, match="folder"):
        P.pgn_positions(tmp_path)


def test_positions_the_pool_cannot_hold_are_left_out():
    assert P.fits_pool(chess.Board())
    assert not P.fits_pool(chess.Board("QQQ5/5k2/8/3K4/8/8/8/8 w - - 0 1"))
    candidates = {"a": chess.STARTING_FEN, "b": "QQQ5/5k2/8/3K4/8/8/8/8 w - - 0 1"}
    assert [p.fen for p in P.sample_positions(candidates, 1, 0)] == [chess.STARTING_FEN]


def test_self_play_is_seeded_varied_and_legal():
    a = P.self_play_positions(300, seed=1)
    assert a == P.self_play_positions(300, seed=1)
    assert len(a) >= 300
    boards = [chess.Board(fen) for fen in a.values()]
    assert all(b.is_valid() for b in boards)
    pieces = np.array([len(b.piece_map()) for b in boards])
    assert pieces.min() < 20 and pieces.max() == 32  # openings to endgames
    chosen = P.dataset_positions(50, seed=1)
    assert len({p.fen for p in chosen}) == 50


def test_fischer_protocol(data_dir):
    chosen = P.dataset_positions(5000, seed=0, pgn=data_dir / "fischer.pgn")
    assert len({P.position_key(chess.Board(p.fen)) for p in chosen}) == 5000
    assert P.split_counts(5000) == tuple(sum(p.split == s for p in chosen) for s in P.SPLITS)


def test_position_key_ignores_move_counters_and_split_counts_add_up():
    a = chess.Board("8/8/8/8/8/8/4k3/4K3 w - - 0 1")
    b = chess.Board("8/8/8/8/8/8/4k3/4K3 w - - 7 40")
    c = chess.Board("8/8/8/8/8/8/4k3/4K3 b - - 0 1")
    assert P.position_key(a) == P.position_key(b) != P.position_key(c)
    for n in (1, 7, 10, 99, 5000):
        train, val, test = P.split_counts(n)
        assert train + val + test == n and train >= val >= 0 and train >= test >= 0
