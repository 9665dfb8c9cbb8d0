"""Tests of twin.core.movecode: the real robot's nine-character move code."""

from __future__ import annotations

import itertools
import re

import chess
import pytest

from twin.errors import IllegalMoveError, MoveCodeError, TwinError
from twin.core.hop import needs_hop
from twin.core.movecode import MoveCode, decode, encode, encode_uci
from twin.core.plan import plan_move

from playouts import CRAFTED_FENS, random_playout_positions


def assert_round_trips(positions: list[chess.Board]) -> dict[str, int]:
    """Encode, print and decode every legal move; return how many of each special kind."""
    kinds = dict.fromkeys(("hop", "capture", "castling", "en_passant", "promotion"), 0)
    kinds["promotion_capture"] = 0
    for board in positions:
        for move in board.legal_moves:
            code = encode(board, move)
            text = str(code)
            assert len(text) == (10 if move.promotion else 9)
            assert text.startswith(move.uci())
            assert decode(text) == code
            assert code.capture == board.is_capture(move)
            assert code.castling == board.is_castling(move)
            assert code.en_passant == board.is_en_passant(move)
            assert code.promotion == (move.promotion is not None)
            for name in list(kinds)[:5]:
                kinds[name] += getattr(code, name)
            kinds["promotion_capture"] += code.promotion and code.capture
    return kinds


def test_round_trip_random_playouts_and_crafted_positions() -> None:
    positions = random_playout_positions(seed=7)
    positions += [chess.Board(fen) for fen in CRAFTED_FENS]
    kinds = assert_round_trips(positions)
    assert all(count > 0 for count in kinds.values()), kinds


def test_round_trip_fischer_games(fischer_positions) -> None:
    positions = [board for game in fischer_positions for board in game]
    assert len(positions) > 500
    kinds = assert_round_trips(positions)
    assert kinds["capture"] > 0 and kinds["castling"] > 0


def test_spec_example_and_special_codes() -> None:
    assert str(encode_uci(chess.Board(), "g1f3")) == "g1f310000"
    assert str(encode_uci(chess.Board(), "e2e4")) == "e2e400000"
    board = chess.Board(CRAFTED_FENS[0])
    assert str(encode_uci(board, "e1g1")) == "e1g110100"  # castling: the rook hops
    assert str(encode_uci(board, "e1c1")) == "e1c110100"
    assert str(encode_uci(chess.Board(CRAFTED_FENS[2]), "e5f6")) == "e5f601010"
    board = chess.Board(CRAFTED_FENS[4])
    assert str(encode_uci(board, "c7c8q")) == "c7c8q00001"
    assert str(encode_uci(board, "c7b8n")) == "c7b8n01001"


def test_decode_fields() -> None:
    code = decode("e7e8q01001")
    assert code == MoveCode(chess.Move.from_uci("e7e8q"), False, True, False, False, True)
    assert code.move.promotion == chess.QUEEN
    assert code.flags == "01001"
    assert decode("g1f310000").hop and not decode("g1f300000").hop


def test_hop_override() -> None:
    board = chess.Board()
    move = chess.Move.from_uci("g1f3")
    assert encode(board, move).hop == needs_hop(board, move) is True
    assert not encode(board, move, hop=False).hop


def test_hop_flag_agrees_with_plan() -> None:
    for board in random_playout_positions(seed=3, games=5) + [chess.Board(f) for f in CRAFTED_FENS]:
        for move in board.legal_moves:
            hops = any(step.kind == "hop" for step in plan_move(board, move))
            assert encode(board, move).hop == hops, (board.fen(), move.uci())


@pytest.mark.parametrize(
    ("code", "fragment"),
    [
        ("g1f3", "has 4 characters"),
        ("g1f3100000x", "has 11 characters"),
        ("", "has 0 characters"),
        ("g1f31000a", "flag 5 (promotion) is 'a'"),
        ("g1f32000 ", "flag 1 (hop) is '2'"),
        ("z1f310000", "is not a UCI move"),
        ("g9f310000", "is not a UCI move"),
        ("g1g100000", "is not a UCI move"),
        ("000000000", "not a move of a piece"),
        ("e7e800001", "promotion flag set but its move names no promoted piece"),
        ("e7e8q00000", "promotion flag clear"),
        ("e7e8k00001", "cannot promote to a king"),
        ("e6e7q00001", "first or last rank"),
    ],
)
def test_decode_errors(code: str, fragment: str) -> None:
    with pytest.raises(MoveCodeError, match=re.escape(fragment)) as info:
        decode(code)
    assert isinstance(info.value, TwinError) and isinstance(info.value, ValueError)
    assert repr(code) in str(info.value)


def test_decode_rejects_non_strings() -> None:
    with pytest.raises(MoveCodeError, match="string"):
        decode(123456789)  # type: ignore[arg-type]


def test_illegal_moves() -> None:
    board = chess.Board()
    for uci in ("e2e5", "g1g3", "e1g1", "e7e5"):
        with pytest.raises(IllegalMoveError) as info:
            encode_uci(board, uci)
        assert uci in str(info.value) and board.fen() in str(info.value)
        assert isinstance(info.value, TwinError) and isinstance(info.value, ValueError)
    with pytest.raises(IllegalMoveError):
        encode(board, chess.Move.null())
    with pytest.raises(MoveCodeError):
        encode_uci(board, "e2e9")


def test_every_flag_combination_decodes() -> None:
    for bits in itertools.product("01", repeat=4):
        code = decode("a2a3" + "".join(bits) + "0")
        assert str(code) == "a2a3" + "".join(bits) + "0"
