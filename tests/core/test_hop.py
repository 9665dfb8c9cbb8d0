"""Tests of twin.core.hop: hop or slide, from the occupancy along the path."""

from __future__ import annotations

import math

import chess
import pytest

from twin import config
from twin.core.grasp_geometry import expected_opening
from twin.core.hop import (
    DEFAULT_CLEARANCE,
    base_radius,
    knight_path_squares,
    needs_hop,
    path_obstacles,
    slide_obstacles,
)
from twin.errors import IllegalMoveError

from playouts import random_playout_positions

S = chess.parse_square


def move(uci: str) -> chess.Move:
    return chess.Move.from_uci(uci)


def names(squares: list[chess.Square]) -> set[str]:
    return {chess.square_name(sq) for sq in squares}


def test_default_clearance_is_the_closed_gripper_footprint() -> None:
    # The fingers closed on the widest grip (the knight's, 8.3 mm opening): the far corner of a
    # 21 mm deep, 25 mm wide finger block, hypot(8.3 + 21, 12.5) = 31.9 mm.
    assert DEFAULT_CLEARANCE == pytest.approx(0.0319, abs=2e-4)
    assert DEFAULT_CLEARANCE == pytest.approx(
        math.hypot(expected_opening(chess.KNIGHT) + config.FINGER_SIZE[2], config.FINGER_SIZE[0] / 2))
    # Less than the open gripper's half-span, which only matters while grasping.
    assert DEFAULT_CLEARANCE < config.GRIPPER_OPEN_WIDTH / 2 + config.FINGER_SIZE[2]
    assert base_radius(chess.KING) == pytest.approx(0.020)
    assert base_radius(chess.PAWN) == pytest.approx(0.010)


def test_knight_from_the_start_position_hops() -> None:
    board = chess.Board()
    assert needs_hop(board, move("g1f3"))
    # g2 lies beside the straight path; f1 and f2 are on the other L-path.
    assert names(path_obstacles(board, move("g1f3"))) == {"g2", "f1", "f2"}
    assert names(path_obstacles(board, move("b1c3"))) == {"b2", "c1", "c2"}


def test_knight_on_an_empty_board_slides() -> None:
    board = chess.Board("k7/8/8/8/3N4/8/8/7K w - - 0 1")
    knight_moves = [m for m in board.legal_moves if m.from_square == S("d4")]
    assert len(knight_moves) == 8
    for m in knight_moves:
        assert not needs_hop(board, m), m.uci()
        assert path_obstacles(board, m) == []


def test_knight_hops_for_any_square_of_either_l_path() -> None:
    for blocker in ("g2", "g3", "f1", "f2"):
        board = chess.Board("k7/8/8/8/8/8/8/K5N1 w - - 0 1")
        board.set_piece_at(S(blocker), chess.Piece(chess.PAWN, chess.BLACK))
        assert path_obstacles(board, move("g1f3")) == [S(blocker)], blocker


def test_knight_path_squares() -> None:
    assert names(knight_path_squares(S("g1"), S("f3"))) == {"g2", "g3", "f1", "f2"}
    assert names(knight_path_squares(S("b1"), S("d2"))) == {"c1", "d1", "b2", "c2"}
    assert names(knight_path_squares(S("e5"), S("c4"))) == {"d5", "c5", "e4", "d4"}
    assert knight_path_squares(S("a1"), S("a3")) == []


def test_rook_along_an_empty_file_slides() -> None:
    board = chess.Board("4k3/8/8/8/8/8/8/R3K3 w - - 0 1")
    assert not needs_hop(board, move("a1a7"))


def test_rook_passes_pawns_and_bishops_beside_its_file_but_not_a_king() -> None:
    # Pawns on the neighbouring file, 50 mm from the path: 31.9 + 10 < 50 mm, so it slides;
    # so does a bishop there: 31.9 + 15 < 50 mm.
    board = chess.Board("4k3/8/8/1P6/1P6/1P6/8/R3K3 w - - 0 1")
    assert path_obstacles(board, move("a1a7")) == []
    board.set_piece_at(S("b4"), chess.Piece(chess.BISHOP, chess.WHITE))
    assert path_obstacles(board, move("a1a7")) == []
    # A king there is wider: 31.9 + 20 > 50 mm, so the rook hops.
    board = chess.Board("8/8/8/1P6/1k6/1P6/8/R3K3 w - - 0 1")
    assert names(path_obstacles(board, move("a1a7"))) == {"b4"}
    # Without the gripper's clearance only the rook's own base sweeps: 15 + 20 < 50 mm.
    assert path_obstacles(board, move("a1a7"), clearance=0.0) == []


def test_pieces_beside_the_ends_only_do_not_block() -> None:
    # b1 is level with the source and b6 beyond the target: the slide comes no closer to them
    # than the grasp and release do. b2 is beside the path itself: a knight there is clear
    # (31.9 + 15 < 50 mm), a king is not (31.9 + 20 > 50 mm).
    board = chess.Board("4k3/8/1B6/8/8/8/8/RB2K3 w - - 0 1")
    assert path_obstacles(board, move("a1a5")) == []
    board.set_piece_at(S("b2"), chess.Piece(chess.KNIGHT, chess.BLACK))
    assert path_obstacles(board, move("a1a5")) == []
    board = chess.Board("8/8/1B6/8/8/8/1k6/RB2K3 w - - 0 1")
    assert names(path_obstacles(board, move("a1a5"))) == {"b2"}


def test_queen_diagonal_with_pieces_beside_the_path() -> None:
    # Qd1-h5: e2, f3, g4 are empty; f2 and e3 sit beside the diagonal, 35.4 mm from it.
    board = chess.Board("4k3/8/8/8/8/4P3/5P2/3Q3K w - - 0 1")
    m = move("d1h5")
    assert names(path_obstacles(board, m)) == {"f2", "e3"}  # gripper: 31.9 + 10 > 35.4 mm
    assert needs_hop(board, m)
    # The queen's own base (18 mm) clears a pawn (10 mm) but not a king (20 mm) beside it.
    assert path_obstacles(board, m, clearance=0.0) == []
    board = chess.Board("8/8/8/8/8/4k3/8/3Q1K2 w - - 0 1")
    assert names(path_obstacles(board, move("d1h5"), clearance=0.0)) == {"e3"}
    assert names(path_obstacles(board, move("d1h5"))) == {"e3"}


def test_castling_rook_hops_over_the_king() -> None:
    board = chess.Board("r3k2r/8/8/8/8/8/8/R3K2R w KQkq - 0 1")
    assert needs_hop(board, move("e1g1"))
    assert names(path_obstacles(board, move("e1g1"))) == {"g1"}
    assert names(path_obstacles(board, move("e1c1"))) == {"c1"}
    board.turn = chess.BLACK
    assert names(path_obstacles(board, move("e8g8"))) == {"g8"}
    assert names(path_obstacles(board, move("e8c8"))) == {"c8"}


def test_captured_pieces_are_removed_first() -> None:
    # En passant: the passed pawn on d5 would sit beside the diagonal e5-d6; it is gone first.
    board = chess.Board("4k3/8/8/3pP3/8/8/8/4K3 w - d6 0 1")
    assert not needs_hop(board, move("e5d6"))
    assert path_obstacles(board, move("e5d6")) == []
    # A piece on the target square is removed before the capturing piece moves.
    board = chess.Board("r3k3/8/8/8/8/8/8/R3K3 w - - 0 1")
    assert board.is_capture(move("a1a8")) and not needs_hop(board, move("a1a8"))


def test_promotions_slide_nothing() -> None:
    board = chess.Board("1r2k3/2P5/8/8/8/8/8/3K4 w - - 0 1")
    for uci in ("c7c8q", "c7b8n"):
        assert path_obstacles(board, move(uci)) == []
        assert not needs_hop(board, move(uci))


def test_slide_obstacles_needs_a_piece_on_the_source() -> None:
    with pytest.raises(ValueError, match="no piece on e4"):
        slide_obstacles({}, S("e4"), S("e5"))


def test_illegal_move_raises() -> None:
    with pytest.raises(IllegalMoveError, match="g1g3"):
        needs_hop(chess.Board(), move("g1g3"))


def test_decision_is_mirror_symmetric_and_monotone_in_clearance() -> None:
    def mirrored(m: chess.Move) -> chess.Move:
        return chess.Move(
            chess.square_mirror(m.from_square), chess.square_mirror(m.to_square), m.promotion
        )

    for board in random_playout_positions(seed=11, games=10):
        mirror = board.mirror()
        for m in board.legal_moves:
            obstacles = path_obstacles(board, m)
            assert [chess.square_mirror(sq) for sq in obstacles] == sorted(
                path_obstacles(mirror, mirrored(m)), key=chess.square_mirror
            )
            narrow = set(path_obstacles(board, m, clearance=0.0))
            assert narrow <= set(obstacles)
            assert m.from_square not in obstacles
