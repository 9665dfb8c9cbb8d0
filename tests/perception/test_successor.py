"""Reading a board in a game (twin.perception.successor): the position one move can reach."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.core.piece_classes import PIECE_CLASSES
from twin.perception.successor import read_successor


def _probabilities(placement: chess.BaseBoard, sure: float = 0.995):
    """Classifier outputs that read ``placement``, each square ``sure`` of itself."""
    occ = np.full(64, 1 - sure)
    pieces = np.zeros((64, 12))
    for sq, piece in placement.piece_map().items():
        occ[sq] = sure
        pieces[sq] = (1 - sure) / 11
        pieces[sq, PIECE_CLASSES.index(piece.symbol())] = sure
    return occ, pieces


def _after(board: chess.Board, *ucis: str) -> chess.Board:
    board = board.copy()
    for uci in ucis:
        board.push_uci(uci)
    return board


def test_the_move_played_is_read_and_a_misread_piece_type_does_not_change_it():
    start = chess.Board()
    occ, pieces = _probabilities(_after(start, "g1f3"))
    # The knight on f3 looks like a bishop to the piece classifier: the squares still say
    # which move was played (g1 emptied, f3 filled), and a bishop could not have got there.
    pieces[chess.F3] = 0
    pieces[chess.F3, PIECE_CLASSES.index("B")] = 0.9
    pieces[chess.F3, PIECE_CLASSES.index("N")] = 0.1
    got = read_successor(occ, pieces, PIECE_CLASSES, start)
    assert got.sure and got.best.move == chess.Move.from_uci("g1f3")
    assert got.runner_up is not None and got.margin > 10
    assert got.to_dict()["best"] == "g1f3"


def test_nothing_moved_is_a_candidate():
    board = _after(chess.Board(), "e2e4")
    got = read_successor(*_probabilities(board), PIECE_CLASSES, board)
    assert got.sure and got.best.move is None and got.to_dict()["best"] == "no change"
    got = read_successor(*_probabilities(board), PIECE_CLASSES, board, include_previous=False)
    assert not got.sure and "contradicts" in got.reason


def test_two_moves_on_the_board_contradict_every_candidate():
    start = chess.Board()
    board = _after(start, "e2e4", "e7e5")
    got = read_successor(*_probabilities(board, sure=0.9999), PIECE_CLASSES, start)
    assert not got.sure
    assert "contradicts every position one move can reach" in got.reason
    assert got.best.second_gap > 6.9  # two squares against it, each by more than 1,000 to 1
    # Two squares at 99 to 1 each are what a tall piece's shadow does: not enough.
    assert read_successor(*_probabilities(board, sure=0.99), PIECE_CLASSES, start).sure


def test_a_promotion_the_pieces_do_not_tell_apart_is_unsure():
    board = chess.Board("8/4P3/8/8/8/8/k7/4K3 w - - 0 1")
    occ, pieces = _probabilities(_after(board, "e7e8q"))
    pieces[chess.E8] = 0
    pieces[chess.E8, PIECE_CLASSES.index("Q")] = 0.5
    pieces[chess.E8, PIECE_CLASSES.index("N")] = 0.5
    got = read_successor(occ, pieces, PIECE_CLASSES, board)
    assert not got.sure and "does not say clearly which" in got.reason
    assert {got.best.move.uci(), got.runner_up.move.uci()} == {"e7e8q", "e7e8n"}
    pieces[chess.E8, PIECE_CLASSES.index("Q")] = 0.999
    pieces[chess.E8, PIECE_CLASSES.index("N")] = 0.001
    got = read_successor(occ, pieces, PIECE_CLASSES, board)
    assert got.sure and got.best.move.uci() == "e7e8q"


def test_a_piece_misread_where_nothing_moved_is_no_contradiction():
    # The d1 queen is read, surely, as a king: the robot knows what stands on d1, and no
    # candidate moves it, so the move is still read; a sure *empty* d1 would contradict.
    start = chess.Board()
    occ, pieces = _probabilities(_after(start, "e2e4"))
    pieces[chess.D1] = 0
    pieces[chess.D1, PIECE_CLASSES.index("K")] = 1.0
    got = read_successor(occ, pieces, PIECE_CLASSES, start)
    assert got.sure and got.best.move.uci() == "e2e4"
    occ[chess.D1] = 0.01  # one square 99 % empty: a tall piece's shadow, not enough alone
    assert read_successor(occ, pieces, PIECE_CLASSES, start).sure
    occ[chess.D1] = 1e-5
    got = read_successor(occ, pieces, PIECE_CLASSES, start)
    assert not got.sure and got.best.worst_square == chess.D1


def test_readings_that_are_each_unsure_decide_together():
    start = chess.Board()
    truth = _after(start, "e2e4")
    occ, pieces = _probabilities(truth)
    # e4 looks only a little occupied and e3 a little too: e4 or e3, each reading unsure.
    occ[chess.E4], occ[chess.E3] = 0.7, 0.3
    pieces[chess.E3] = pieces[chess.E4]  # a pawn, if anything stands there
    one = read_successor(occ, pieces, PIECE_CLASSES, start, include_previous=False)
    assert not one.sure and one.best.move == chess.Move.from_uci("e2e4")
    assert 0 < one.margin < 4.6 and "e4 or e3" in one.reason
    assert one.evidence["e2e4"] == one.best.log_likelihood
    two = read_successor(occ, pieces, PIECE_CLASSES, start, include_previous=False,
                         prior=one.evidence)
    assert two.margin == pytest.approx(2 * one.margin)
    three = read_successor(occ, pieces, PIECE_CLASSES, start, include_previous=False,
                           prior=two.evidence)
    assert three.sure and three.best.move == chess.Move.from_uci("e2e4")
    # A view that sees the other move as clearly cancels what the first two saw.
    occ[chess.E4], occ[chess.E3] = 0.3, 0.7
    against = read_successor(occ, pieces, PIECE_CLASSES, start, include_previous=False,
                             prior=one.evidence)
    assert not against.sure and abs(against.margin) < 1e-6


def test_an_empty_square_behind_a_queen_may_look_occupied():
    board = chess.Board("4k3/1Q6/8/8/8/8/8/4K3 w - - 0 1")
    after = _after(board, "b7c7")
    occ, pieces = _probabilities(after, sure=0.9999)
    occ[chess.C8] = 0.99995  # the queen's head in c8's crop: read occupied, 20,000 to 1
    white_side = (0.0, -0.6)  # the camera on White's side, in front of rank 1
    assert not read_successor(occ, pieces, PIECE_CLASSES, board).sure
    got = read_successor(occ, pieces, PIECE_CLASSES, board, camera_xy=white_side)
    assert got.sure and got.best.move == chess.Move.from_uci("b7c7")
    # From Black's side c8 stands in front of the queen: nothing hides it.
    assert not read_successor(occ, pieces, PIECE_CLASSES, board, camera_xy=(0.0, 0.6)).sure


def test_the_square_towards_the_camera():
    from twin.perception.successor import front_squares

    white = front_squares((0.0, -0.6))
    assert white[chess.C8] == chess.C7 and white[chess.E1] == -1
    left = front_squares((-0.6, 0.0))  # beside the a-file
    assert left[chess.D4] == chess.C4 and left[chess.A5] == -1
