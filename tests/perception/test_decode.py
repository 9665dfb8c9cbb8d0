"""Tests of twin.perception.decode: the most probable placement a game can reach."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.errors import RecognitionInputError
from twin.perception import legality
from twin.perception.decode import (
    PIECE_SCREEN,
    decode_valid_placement,
    label_log_likelihoods,
    unclassified_squares_matter,
)
from twin.core.piece_classes import CHESSCOG_PIECE_CLASSES, PIECE_CLASSES
from twin.perception.fen import assemble_placement, class_index


def _arrays_for(board: chess.BaseBoard, classes=PIECE_CLASSES, sure: float = 0.95):
    """Probabilities that say ``board`` with confidence ``sure`` on every square."""
    occupancy = np.full(64, 1.0 - sure)
    pieces = np.full((64, 12), (1.0 - sure) / 11)
    for square, piece in board.piece_map().items():
        occupancy[square] = sure
        pieces[square, class_index(piece, classes)] = sure
    return occupancy, pieces


def _say(pieces, square, probabilities: dict[str, float], classes=PIECE_CLASSES):
    """Overwrite a square's class probabilities (the rest share what is left)."""
    rest = (1.0 - sum(probabilities.values())) / (12 - len(probabilities))
    pieces[square] = rest
    for symbol, p in probabilities.items():
        pieces[square, classes.index(symbol)] = p


def test_a_valid_reading_is_left_as_it_is():
    board = chess.BaseBoard("r1bqkbnr/pppp1ppp/2n5/4p3/4P3/5N2/PPPP1PPP/RNBQKB1R")
    occupancy, pieces = _arrays_for(board)
    decoded = decode_valid_placement(occupancy, pieces)
    assert decoded.placement_fen == board.board_fen()
    assert decoded.placement_fen == assemble_placement(occupancy, pieces).placement_fen
    assert np.all(decoded.square_probabilities > 0.9)


def test_a_queen_read_as_a_second_king_becomes_a_queen_again():
    board = chess.BaseBoard(chess.STARTING_BOARD_FEN)
    occupancy, pieces = _arrays_for(board)
    _say(pieces, chess.D1, {"K": 0.55, "Q": 0.40})  # a crown that looks like a cross
    assert assemble_placement(occupancy, pieces).board().piece_at(chess.D1) == chess.Piece.from_symbol("K")
    decoded = decode_valid_placement(occupancy, pieces)
    assert decoded.placement_fen == chess.STARTING_BOARD_FEN


def test_the_more_likely_king_square_wins():
    occupancy, pieces = _arrays_for(chess.BaseBoard("4k3/8/8/8/8/8/8/3QK3"))
    _say(pieces, chess.D1, {"K": 0.9, "Q": 0.09})  # the queen looks more like a king ...
    _say(pieces, chess.E1, {"K": 0.6, "Q": 0.39})  # ... than the king does: d1 gets it
    decoded = decode_valid_placement(occupancy, pieces)
    assert decoded.board().piece_at(chess.D1) == chess.Piece.from_symbol("K")
    assert decoded.board().piece_at(chess.E1) == chess.Piece.from_symbol("Q")


def test_a_missing_king_is_put_where_it_is_most_likely():
    occupancy, pieces = _arrays_for(chess.BaseBoard("4k3/8/8/8/8/8/8/4K3"))
    occupancy[chess.E1] = 0.3  # hidden behind the gripper finger: read as empty
    assert assemble_placement(occupancy, pieces).board().king(chess.WHITE) is None
    decoded = decode_valid_placement(occupancy, pieces)
    assert decoded.placement_fen == "4k3/8/8/8/8/8/8/4K3"
    assert decoded.square_probabilities[chess.E1] == pytest.approx(0.3 * 0.95)


def test_both_kings_wanting_one_square_are_split():
    occupancy, pieces = _arrays_for(chess.BaseBoard("8/8/8/8/8/8/8/8"))
    occupancy[[chess.E4, chess.E5, chess.A1]] = 0.95
    _say(pieces, chess.E4, {"K": 0.5, "k": 0.45})
    _say(pieces, chess.E5, {"K": 0.2, "k": 0.3})
    _say(pieces, chess.A1, {"K": 0.3, "k": 0.1, "R": 0.5})
    decoded = decode_valid_placement(occupancy, pieces)
    assert decoded.board().king(chess.WHITE) != decoded.board().king(chess.BLACK)
    assert {decoded.board().king(chess.WHITE), decoded.board().king(chess.BLACK)} <= {
        chess.E4, chess.E5, chess.A1}
    assert sum(p.piece_type == chess.KING for p in decoded.board_map.values()) == 2


def test_pawns_on_the_back_ranks_are_ruled_out():
    occupancy, pieces = _arrays_for(chess.BaseBoard("4k3/8/8/8/8/8/8/4K3"))
    occupancy[chess.A8] = 0.95
    _say(pieces, chess.A8, {"p": 0.6, "r": 0.3})
    assert decode_valid_placement(occupancy, pieces).board().piece_at(chess.A8) == chess.Piece.from_symbol("r")


def test_a_ninth_pawn_and_unreachable_material_are_repaired():
    # Nine white pawns: the least sure one is something else.
    board = chess.BaseBoard("4k3/8/8/8/8/P7/PPPPPPPP/4K3")
    occupancy, pieces = _arrays_for(board)
    _say(pieces, chess.A3, {"P": 0.5, "B": 0.45})
    decoded = decode_valid_placement(occupancy, pieces)
    assert decoded.board().piece_at(chess.A3) == chess.Piece.from_symbol("B")
    # Eight pawns and a third knight: no pawn could have promoted, so the doubtful knight goes.
    board = chess.BaseBoard("4k3/8/8/8/8/8/PPPPPPPP/1NN1K1N1")
    occupancy, pieces = _arrays_for(board)
    _say(pieces, chess.G1, {"N": 0.6, "B": 0.35})
    decoded = decode_valid_placement(occupancy, pieces)
    assert decoded.board().piece_at(chess.G1) == chess.Piece.from_symbol("B")
    position = legality.check_position(legality.placement_to_board(decoded.placement_fen, turn=chess.WHITE))
    assert isinstance(position, legality.Valid)


def test_chesscog_class_order_decodes_the_same():
    board = chess.BaseBoard(chess.STARTING_BOARD_FEN)
    occupancy, pieces = _arrays_for(board, CHESSCOG_PIECE_CLASSES)
    _say(pieces, chess.D8, {"k": 0.55, "q": 0.4}, CHESSCOG_PIECE_CLASSES)
    decoded = decode_valid_placement(occupancy, pieces, classes=CHESSCOG_PIECE_CLASSES)
    assert decoded.placement_fen == chess.STARTING_BOARD_FEN


def test_log_likelihoods_follow_the_two_stage_model():
    occupancy = np.full(64, 0.8)
    pieces = np.full((64, 12), 1 / 12)
    ll = label_log_likelihoods(occupancy, pieces)
    assert ll.shape == (64, 13)
    assert np.exp(ll[0, 0]) == pytest.approx(0.2)
    assert np.exp(ll[0, 1]) == pytest.approx(0.8 / 12)


def test_bad_input_is_named():
    occupancy, pieces = _arrays_for(chess.BaseBoard())
    with pytest.raises(RecognitionInputError, match="shape"):
        decode_valid_placement(occupancy[:10], pieces)
    with pytest.raises(RecognitionInputError, match=r"\[0, 1\]"):
        decode_valid_placement(occupancy, pieces * 5)
    with pytest.raises(RecognitionInputError, match="12 distinct"):
        decode_valid_placement(occupancy, pieces, classes=PIECE_CLASSES[:11] + ("B",))


def _random_reading(rng, board: chess.BaseBoard):
    """Noisy probabilities of ``board``: some squares doubtful, some pieces confused."""
    occupancy, pieces = _arrays_for(board, sure=0.9)
    occupancy = np.clip(occupancy + rng.normal(0, 0.2, 64), 0, 1) ** rng.uniform(0.5, 3)
    pieces = pieces * rng.uniform(0.2, 1.0, (64, 12)) ** 3
    return occupancy, pieces / pieces.sum(axis=1, keepdims=True)


def test_unclassified_squares_that_cannot_matter_leave_the_decoding_unchanged():
    rng = np.random.default_rng(3)
    boards = [chess.BaseBoard(), chess.BaseBoard("4k3/8/8/8/8/8/8/4K3"),
              chess.BaseBoard("r1bq1rk1/pp2bppp/2n1pn2/3p4/3P4/2NBPN2/PP3PPP/R2Q1RK1")]
    told = {True: 0, False: 0}
    for i in range(300):
        occupancy, pieces = _random_reading(rng, boards[i % 3])
        classified = occupancy >= rng.choice([PIECE_SCREEN, 0.2, 0.45])
        matter = unclassified_squares_matter(occupancy, np.where(classified[:, None], pieces, 0),
                                             classified)
        told[matter] += 1
        if matter:
            continue
        full = decode_valid_placement(occupancy, pieces).placement_fen
        for fill in (np.zeros((64, 12)), rng.dirichlet(np.full(12, 0.2), 64)):
            fill[:, PIECE_CLASSES.index("k")] = 1.0  # a king on every unseen square, at worst
            fill /= fill.sum(axis=1, keepdims=True)
            screened = np.where(classified[:, None], pieces, fill)
            assert decode_valid_placement(occupancy, screened).placement_fen == full
    assert told[True] > 10 and told[False] > 100  # both answers were put to the test


def test_a_king_only_an_unclassified_square_can_hold_matters():
    board = chess.BaseBoard("4k3/8/8/8/8/8/8/4K3")
    occupancy, pieces = _arrays_for(board)
    occupancy[chess.E8] = 0.02  # the black king all but missed by the occupancy classifier
    classified = occupancy >= PIECE_SCREEN
    assert not classified[chess.E8]
    assert unclassified_squares_matter(occupancy, pieces, classified)
    screened = np.where(classified[:, None], pieces, 0.0)
    assert decode_valid_placement(occupancy, pieces).placement_fen == board.board_fen()
    assert decode_valid_placement(occupancy, screened).placement_fen != board.board_fen()
    assert not unclassified_squares_matter(occupancy, pieces, np.ones(64, bool))
    occupancy[chess.E8] = 0.95
    assert not unclassified_squares_matter(occupancy, pieces, occupancy >= PIECE_SCREEN)


def test_an_unclassified_square_called_occupied_matters():
    occupancy, pieces = _arrays_for(chess.BaseBoard())
    classified = np.ones(64, bool)
    classified[chess.A2] = False  # occupancy 0.95, but the piece classifier did not see it
    assert unclassified_squares_matter(occupancy, pieces, classified)
    with pytest.raises(RecognitionInputError, match="classified"):
        unclassified_squares_matter(occupancy, pieces, classified[:10])
