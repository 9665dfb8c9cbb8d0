"""Tests of twin.perception.legality: the two-step legality check of a recognized position."""

from __future__ import annotations

import random

import chess
import pytest

from twin.errors import RecognitionInputError, TwinError
from twin.perception import legality
from twin.perception.legality import (
    Halt,
    MoveFound,
    NoChange,
    Retry,
    Valid,
    check_position,
    explain_change,
    placement_to_board,
)

START = chess.STARTING_BOARD_FEN


def _after(fen: str, uci: str, chess960: bool = False) -> tuple[chess.Board, str]:
    """The position and the placement after one move."""
    board = chess.Board(fen, chess960=chess960)
    after = board.copy()
    after.push_uci(uci)
    return board, after.board_fen()


def _found(previous: chess.Board, placement: str) -> MoveFound:
    outcome = explain_change(previous, placement)
    assert isinstance(outcome, MoveFound), outcome
    return outcome


# --------------------------------------------------------------------------------------------
# Step 1
# --------------------------------------------------------------------------------------------
def test_start_position_is_valid():
    board = placement_to_board(START, turn=chess.WHITE)
    outcome = check_position(board)
    assert outcome == Valid(board)
    assert board.fen() == chess.STARTING_FEN


@pytest.mark.parametrize(
    ("placement", "words"),
    [
        ("rnbq1bnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR", ["no black king"]),
        ("8/8/8/8/8/8/8/8", ["empty", "no white king", "no black king"]),
        ("rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKKNR", ["2 white kings", "e1, f1"]),
        ("rnbqkbnr/pppppppp/8/8/8/P7/PPPPPPPP/RNBQKBNR", ["White has 9 pawns"]),
        ("rnbqkbnr/pppppppp/8/8/8/8/PPPPPPP1/RNBQKBNP", ["back rank", "h1"]),
        ("rnbqkbnr/pppppppp/8/8/8/N7/PPPPPPPP/RNBQKBNR", ["White has 17 pieces"]),
        ("rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RQBQKBNR", ["White's material", "promotions"]),
    ],
)
def test_retry_reasons(placement, words):
    outcome = check_position(placement_to_board(placement, turn=chess.WHITE))
    assert isinstance(outcome, Retry)
    assert outcome.status != chess.STATUS_VALID
    text = "; ".join(outcome.reasons)
    for word in words:
        assert word in text, text


def test_retry_when_both_kings_in_check():
    # The white rook on e1 checks the black king; the black rook on a1 checks the white king.
    board = placement_to_board("4k3/8/8/8/8/8/8/r3R1K1", turn=chess.WHITE)
    outcome = check_position(board)
    assert isinstance(outcome, Retry)
    assert outcome.status & chess.STATUS_OPPOSITE_CHECK
    assert any("Black is in check, but White is to move" in r for r in outcome.reasons)


def test_retry_for_impossible_check():
    board = placement_to_board("4k3/8/8/8/8/3n1n2/8/4K3", turn=chess.WHITE)
    outcome = check_position(board)
    assert isinstance(outcome, Retry)
    assert any("no move can produce" in r for r in outcome.reasons)


# --------------------------------------------------------------------------------------------
# placement_to_board
# --------------------------------------------------------------------------------------------
def test_placement_to_board_turn_from_previous():
    previous = chess.Board()
    board = placement_to_board("rnbqkbnr/pppppppp/8/8/4P3/8/PPPP1PPP/RNBQKBNR", previous=previous)
    assert board.turn == chess.BLACK
    assert board.castling_rights == previous.castling_rights
    assert board.ep_square == chess.E3  # the double push just made
    assert board.fullmove_number == 1


def test_placement_to_board_drops_inconsistent_castling_rights():
    previous = chess.Board("r3k2r/8/8/8/8/8/8/R3K2R w KQkq - 0 1")
    after_king = placement_to_board("r3k2r/8/8/8/8/8/8/R4K1R", previous=previous)
    assert not after_king.has_castling_rights(chess.WHITE)
    assert after_king.has_kingside_castling_rights(chess.BLACK)
    assert after_king.has_queenside_castling_rights(chess.BLACK)
    after_rook = placement_to_board("r3k2r/8/8/8/8/8/8/1R2K2R", previous=previous)
    assert after_rook.has_kingside_castling_rights(chess.WHITE)
    assert not after_rook.has_queenside_castling_rights(chess.WHITE)
    assert after_rook.status() == chess.STATUS_VALID


def test_placement_to_board_does_not_invent_rights():
    previous = chess.Board("r3k2r/8/8/8/8/8/8/R3K2R w - - 0 1")
    board = placement_to_board("r3k2r/8/8/8/8/8/8/R3K1R1", previous=previous)
    assert board.castling_rights == chess.BB_EMPTY


def test_placement_to_board_without_previous():
    board = placement_to_board("r3k2r/8/8/8/8/8/8/4K2R", turn=chess.BLACK)
    assert board.turn == chess.BLACK
    assert board.castling_rights == chess.BB_H1 | chess.BB_A8 | chess.BB_H8
    assert board.ep_square is None
    with pytest.raises(RecognitionInputError):
        placement_to_board(START)


def test_placement_to_board_same_placement_keeps_ep():
    previous = chess.Board("rnbqkbnr/ppp1p1pp/8/3pPp2/8/8/PPPP1PPP/RNBQKBNR w KQkq f6 0 3")
    board = placement_to_board(previous.board_fen(), turn=chess.WHITE, previous=previous)
    assert board.ep_square == chess.F6
    assert board.fullmove_number == 3


@pytest.mark.parametrize("bad", ["", "rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP", "xnbqkbnr/8/8/8/8/8/8/8",
                                 chess.STARTING_FEN, "9/8/8/8/8/8/8/8"])
def test_unparsable_placement_is_a_typed_error(bad):
    with pytest.raises(RecognitionInputError) as info:
        placement_to_board(bad, turn=chess.WHITE)
    assert isinstance(info.value, TwinError) and isinstance(info.value, ValueError)
    with pytest.raises(RecognitionInputError):
        explain_change(chess.Board(), bad)


# --------------------------------------------------------------------------------------------
# Step 2
# --------------------------------------------------------------------------------------------
def test_normal_move():
    previous, placement = _after(chess.STARTING_FEN, "g1f3")
    found = _found(previous, placement)
    assert found.move == chess.Move.from_uci("g1f3")
    assert found.san == "Nf3"
    assert found.board_after.board_fen() == placement
    assert found.board_after.turn == chess.BLACK
    assert previous.fen() == chess.STARTING_FEN  # left unchanged


def test_capture():
    fen = "rnbqkbnr/ppp1pppp/8/3p4/4P3/8/PPPP1PPP/RNBQKBNR w KQkq - 0 2"
    found = _found(*_after(fen, "e4d5"))
    assert found.san == "exd5"
    assert found.board_after.halfmove_clock == 0


@pytest.mark.parametrize(
    ("fen", "uci", "san"),
    [
        ("r3k2r/pppq1ppp/2n2n2/4p3/4P3/2N2N2/PPPQ1PPP/R3K2R w KQkq - 0 1", "e1g1", "O-O"),
        ("r3k2r/pppq1ppp/2n2n2/4p3/4P3/2N2N2/PPPQ1PPP/R3K2R w KQkq - 0 1", "e1c1", "O-O-O"),
        ("r3k2r/pppq1ppp/2n2n2/4p3/4P3/2N2N2/PPPQ1PPP/R3K2R b KQkq - 0 1", "e8g8", "O-O"),
        ("r3k2r/pppq1ppp/2n2n2/4p3/4P3/2N2N2/PPPQ1PPP/R3K2R b KQkq - 0 1", "e8c8", "O-O-O"),
    ],
)
def test_castling(fen, uci, san):
    previous, placement = _after(fen, uci)
    found = _found(previous, placement)
    assert found.move == chess.Move.from_uci(uci)
    assert found.san == san


def test_king_one_step_is_not_castling():
    fen = "r3k2r/pppq1ppp/2n2n2/4p3/4P3/2N2N2/PPPQ1PPP/R3K2R w KQkq - 0 1"
    found = _found(*_after(fen, "e1f1"))
    assert found.san == "Kf1"
    assert not found.board_after.has_castling_rights(chess.WHITE)


@pytest.mark.parametrize(
    ("fen", "uci", "san"),
    [
        ("rnbqkbnr/ppp1p1pp/8/3pPp2/8/8/PPPP1PPP/RNBQKBNR w KQkq f6 0 3", "e5f6", "exf6"),
        ("rnbqkbnr/pppp1ppp/8/8/3PpP2/8/PPP1P1PP/RNBQKBNR b KQkq d3 0 3", "e4d3", "exd3"),
    ],
)
def test_en_passant(fen, uci, san):
    previous, placement = _after(fen, uci)
    found = _found(previous, placement)
    assert found.san == san
    assert previous.is_en_passant(found.move)


@pytest.mark.parametrize("promotion", ["q", "r", "b", "n"])
@pytest.mark.parametrize(
    ("fen", "uci"),
    [
        ("1r2k3/2P5/8/8/8/8/5p2/3K2R1 w - - 0 1", "c7c8"),  # promotion
        ("1r2k3/2P5/8/8/8/8/5p2/3K2R1 w - - 0 1", "c7b8"),  # promotion with capture
        ("1r2k3/2P5/8/8/8/8/5p2/3K2R1 b - - 0 1", "f2f1"),
        ("1r2k3/2P5/8/8/8/8/5p2/3K2R1 b - - 0 1", "f2g1"),
    ],
)
def test_promotion_every_piece(fen, uci, promotion):
    previous, placement = _after(fen, uci + promotion)
    found = _found(previous, placement)
    assert found.move == chess.Move.from_uci(uci + promotion)
    assert found.board_after.piece_at(found.move.to_square).symbol().lower() == promotion


def test_no_change():
    board = chess.Board()
    assert explain_change(board, START) == NoChange()
    assert explain_change(board, chess.Board()) == NoChange()


def test_halt_for_teleported_piece():
    previous = chess.Board()
    # The knight on b1 jumps to b5: no legal move does that.
    outcome = explain_change(previous, "rnbqkbnr/pppppppp/8/1N6/8/8/PPPPPPPP/R1BQKBNR")
    assert isinstance(outcome, Halt)
    assert outcome.differing_squares == (chess.B1, chess.B5)
    assert outcome.candidates == ()
    assert "b1, b5" in outcome.reason


def test_halt_for_two_moves_at_once():
    previous = chess.Board()
    outcome = explain_change(previous, "rnbqkbnr/pppp1ppp/8/4p3/4P3/8/PPPP1PPP/RNBQKBNR")
    assert isinstance(outcome, Halt)
    assert outcome.differing_squares == (chess.E2, chess.E4, chess.E5, chess.E7)
    assert "two moves" in outcome.reason


def test_halt_for_the_wrong_side():
    previous = chess.Board()
    outcome = explain_change(previous, "rnbqkbnr/pppp1ppp/8/4p3/8/8/PPPPPPPP/RNBQKBNR")
    assert isinstance(outcome, Halt)
    assert outcome.differing_squares == (chess.E5, chess.E7)
    assert "but White is to move" in outcome.reason


def test_halt_for_disappearing_piece():
    outcome = explain_change(chess.Board(), "rnbqkbnr/pppppppp/8/8/8/8/PPPP1PPP/RNBQKBNR")
    assert isinstance(outcome, Halt)
    assert outcome.differing_squares == (chess.E2,)


def test_ambiguity_halts_with_every_candidate(monkeypatch):
    previous, placement = _after(chess.STARTING_FEN, "e2e4")
    moves = [chess.Move.from_uci("e2e4"), chess.Move.from_uci("d2d4")]
    monkeypatch.setattr(legality, "moves_giving", lambda board, target: moves)
    outcome = explain_change(previous, placement)
    assert isinstance(outcome, Halt)
    assert outcome.candidates == tuple(moves)
    assert "ambiguous" in outcome.reason and "e4" in outcome.reason and "d4" in outcome.reason
    assert outcome.differing_squares == (chess.E2, chess.E4)


def test_chess960_castling_without_king_move():
    # King already on g1: O-O only moves the rook; python-chess encodes it as g1h1.
    previous, placement = _after("1r4kr/8/8/8/8/8/8/6KR w Hh - 0 1", "g1h1", chess960=True)
    found = _found(previous, placement)
    assert found.san == "O-O"
    assert found.board_after.piece_at(chess.F1) == chess.Piece(chess.ROOK, chess.WHITE)


# --------------------------------------------------------------------------------------------
# Round trips
# --------------------------------------------------------------------------------------------
def _playout(rng: random.Random, board: chess.Board, plies: int):
    for _ in range(plies):
        moves = list(board.legal_moves)
        if not moves:
            return
        # Prefer promotions, castling and en passant a little, so the round trip meets them.
        special = [m for m in moves
                   if m.promotion or board.is_castling(m) or board.is_en_passant(m)]
        move = rng.choice(special) if special and rng.random() < 0.5 else rng.choice(moves)
        yield board, move
        board.push(move)


@pytest.mark.parametrize("chess960", [False, True])
def test_round_trip_random_playouts(chess960):
    rng = random.Random(20240607 + chess960)
    kinds = set()
    count = 0
    for game in range(12):
        start = (chess.Board.from_chess960_pos(rng.randrange(960)) if chess960 else chess.Board())
        for board, move in _playout(rng, start, 150):
            after = board.copy(stack=False)
            after.push(move)
            found = _found(board, after.board_fen())
            assert found.move == move
            assert found.board_after.fen() == after.fen()
            # Step 1 agrees: a position reached by legal moves is valid once completed.
            rebuilt = placement_to_board(after.board_fen(), previous=board)
            assert isinstance(check_position(rebuilt), Valid)
            assert rebuilt.castling_rights == after.castling_rights
            assert rebuilt.ep_square == after.ep_square
            kinds.update(k for k, flag in (("castle", board.is_castling(move)),
                                           ("ep", board.is_en_passant(move)),
                                           ("promo", move.promotion is not None),
                                           ("capture", board.is_capture(move))) if flag)
            count += 1
    assert count > 1000
    assert {"castle", "ep", "promo", "capture"} <= kinds
