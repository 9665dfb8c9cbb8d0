"""Tests of twin.game.perceive: the oracle's reading and the two-step check applied to readings."""

import chess
import pytest

from twin.game.perceive import MAX_RETRIES, perceive, read_placement
from twin.scenes.builder import set_piece_pose
from twin.perception.legality import Halt, MoveFound, NoChange
from twin.scenes.builder import build_scene

START = chess.Board()


def _reader(*placements):
    """A reader that sees the given placements in turn (the last one from then on)."""
    boards = [None if p is None else chess.BaseBoard(p) for p in placements]
    return lambda attempt, previous=None, moved=False: boards[min(attempt, len(boards) - 1)]


def test_the_oracle_reads_the_pieces_standing_on_the_board():
    fen = "r3k2r/8/8/8/3pP3/8/1p4q1/4K1R1 b kq e3 0 1"
    scene = build_scene(fen=fen)
    assert read_placement(scene).board_fen() == chess.Board(fen).board_fen()
    name = next(p.name for p in scene.placements if p.square == chess.G1)
    set_piece_pose(scene.data, name, (0.0, 0.6, 0.0), 0.0)  # lifted off the board: no longer seen
    import mujoco
    mujoco.mj_forward(scene.model, scene.data)
    assert read_placement(scene).piece_at(chess.G1) is None


def test_a_legal_change_is_the_move_found():
    after = START.copy()
    after.push_uci("g1f3")
    seen = perceive(START, _reader(after.board_fen()))
    assert isinstance(seen.outcome, MoveFound) and seen.outcome.move.uci() == "g1f3"
    assert seen.retries == 0 and seen.recognized == after.board_fen()


def test_an_unchanged_board_is_no_change():
    assert isinstance(perceive(START, _reader(START.board_fen())).outcome, NoChange)


def test_an_invalid_reading_is_read_again_and_a_good_one_accepted():
    after = START.copy()
    after.push_uci("e2e4")
    two_kings = after.board_fen().replace("RNBQKBNR", "RNBQKBNK")
    seen = perceive(START, _reader(two_kings, after.board_fen()))
    assert isinstance(seen.outcome, MoveFound) and seen.retries == 1
    assert seen.retry_reasons and "king" in seen.retry_reasons[0][0]


def test_a_reading_that_stays_invalid_halts_after_the_retries():
    seen = perceive(START, _reader("rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNK"))
    assert isinstance(seen.outcome, Halt) and seen.readings == MAX_RETRIES + 1
    assert "not a valid position" in seen.outcome.reason


@pytest.mark.parametrize("moves", [["e2e4", "e7e5"], ["e2e4", "d2d4"]])
def test_a_change_no_single_move_explains_halts(moves):
    board = chess.BaseBoard()
    for uci in moves:  # both moves by hand, whoever's turn
        move = chess.Move.from_uci(uci)
        board.set_piece_at(move.to_square, board.remove_piece_at(move.from_square))
    seen = perceive(START, _reader(board.board_fen()))
    assert isinstance(seen.outcome, Halt) and len(seen.outcome.differing_squares) == 4
    assert seen.to_dict()["halt_reason"] == seen.outcome.reason


def test_an_unsure_reading_is_read_again_and_halts_when_none_is_sure():
    after = START.copy()
    after.push_uci("e2e4")
    seen = perceive(START, _reader(None, after.board_fen()))
    assert isinstance(seen.outcome, MoveFound) and seen.outcome.move.uci() == "e2e4"
    assert seen.retries == 1 and seen.retry_reasons == [["the reading was unsure"]]

    class Unsure:
        last = {"successor": {"reason": "the board does not say clearly which: e4 or d4"}}

        def __call__(self, attempt, previous=None, moved=False):
            assert previous is START  # the reader is given the robot's own last position
            assert moved  # and told the human's turn is over
            return None

    seen = perceive(START, Unsure(), moved=True)
    assert isinstance(seen.outcome, Halt) and seen.readings == MAX_RETRIES + 1
    assert "no reading was sure" in seen.outcome.reason and "e4 or d4" in seen.outcome.reason
