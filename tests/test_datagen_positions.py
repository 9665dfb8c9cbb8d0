"""Positions of a data set: PGN sampling, self-play, splits, bad input; per-image parameters."""

from __future__ import annotations

import json

import chess
import numpy as np
import pytest

from twin import config
from twin.datagen import positions as P
from twin.datagen.errors import NotEnoughPositionsError, PgnError
from twin.datagen.randomize import Ranges, draw_params, params_to_json
from twin.datagen.settings import GenerationConfig, sample_seed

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


def test_params_are_seeded_recorded_and_in_range():
    board = chess.Board("r1bqkb1r/pppp1ppp/2n2n2/4p3/2B1P3/5N2/PPPP1PPP/RNBQK2R w KQkq - 4 4")
    ranges = Ranges()
    a = draw_params(np.random.default_rng(sample_seed(0, 7)), board, ranges)
    b = draw_params(np.random.default_rng(sample_seed(0, 7)), board, ranges)
    c = draw_params(np.random.default_rng(sample_seed(0, 8)), board, ranges)
    assert params_to_json(a) == params_to_json(b) != params_to_json(c)
    values = json.loads(params_to_json(a))
    assert set(values["offsets"]) == {chess.square_name(s) for s in board.piece_map()}
    assert max(abs(v) for xy in values["offsets"].values() for v in xy) <= ranges.piece_offset
    king = values["offsets"]["e8"]
    assert max(abs(v) for v in king) <= (config.SQUARE_SIZE - 0.040) / 2
    assert abs(values["board_pose"][0]) <= ranges.board_shift
    assert {light["name"] for light in values["lights"]} == {"key", "fill", "ceiling"}
    assert ranges.jpeg_quality[0] <= values["sensor"]["jpeg_quality"] <= ranges.jpeg_quality[1]
    assert sample_seed(0, 7) != sample_seed(1, 7) and sample_seed(0, 7) == sample_seed(0, 7)


def test_config_round_trip():
    cfg = GenerationConfig(positions=10, seed=2, width=320, height=180, shard_size=3)
    assert GenerationConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    assert cfg.shard_ranges() == [(0, 3), (3, 6), (6, 9), (9, 10)]
