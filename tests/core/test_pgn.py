"""Tests of twin.core.pgn: reading every game of a PGN file, or chosen games by number."""

import pytest

from twin.core.pgn import PgnError, iter_games, read_games
from twin.errors import TwinError

TWO_GAMES = """[Event "a"]
[White "Ä"]

1. e4 e5 2. Nf3 Nc6 1-0

[Event "b"]

1. d4 d5 0-1
"""


@pytest.fixture
def two_games(tmp_path):
    path = tmp_path / "two.pgn"
    path.write_text(TWO_GAMES, encoding="utf-8")
    return path


def test_iter_games_yields_every_game_in_file_order(two_games):
    games = list(iter_games(two_games))
    assert [g.headers["Event"] for g in games] == ["a", "b"]
    assert [m.uci() for m in games[0].mainline_moves()] == ["e2e4", "e7e5", "g1f3", "b8c6"]
    assert games[0].headers["White"] == "Ä"


def test_a_latin1_file_is_read_too(tmp_path):
    path = tmp_path / "latin.pgn"
    path.write_bytes(TWO_GAMES.encode("latin-1"))
    assert next(iter_games(path)).headers["White"] == "Ä"


def test_read_games_picks_games_by_one_based_number(two_games):
    games = read_games(two_games, [2])
    assert list(games) == [2] and games[2].headers["Event"] == "b"
    assert set(read_games(two_games, [2, 1, 2])) == {1, 2}


@pytest.mark.parametrize("numbers, needle", [([], "no game numbers"), ([0], "1-based"),
                                             ([3], "holds 2 games; no game number 3")])
def test_bad_game_numbers_are_pgn_errors(two_games, numbers, needle):
    with pytest.raises(PgnError, match=needle):
        read_games(two_games, numbers)


def test_files_that_are_not_pgn_are_named_in_the_error(tmp_path):
    with pytest.raises(PgnError, match="not found"):
        next(iter_games(tmp_path / "missing.pgn"))
    with pytest.raises(PgnError, match="is a folder"):
        next(iter_games(tmp_path))
    binary = tmp_path / "b.pgn"
    binary.write_bytes(b"\x00\x01\x02")
    with pytest.raises(PgnError, match="binary data"):
        next(iter_games(binary))
    empty = tmp_path / "empty.pgn"
    empty.write_text("")
    with pytest.raises(PgnError, match="holds no game"):
        read_games(empty, [1])
    assert issubclass(PgnError, TwinError)


def test_a_game_with_an_illegal_move_or_no_moves_is_refused(tmp_path):
    illegal = tmp_path / "illegal.pgn"
    illegal.write_text('[Event "x"]\n\n1. e4 e4 *\n')
    with pytest.raises(PgnError, match="game 1: python-chess cannot parse it"):
        read_games(illegal, [1])
    nomoves = tmp_path / "nomoves.pgn"
    nomoves.write_text('[Event "x"]\n\n*\n')
    with pytest.raises(PgnError, match="has no moves"):
        read_games(nomoves, [1])


def test_the_fischer_records_read_as_legal_games(fischer_positions):
    assert len(fischer_positions) == 20  # conftest's FISCHER_GAMES
    for positions in fischer_positions:
        assert len(positions) > 1 and all(board.is_valid() for board in positions)
    assert len({positions[-1].fen() for positions in fischer_positions}) == 20
