"""Tests of twin.core.plan: a chess move as the robot's primitive steps."""

from __future__ import annotations

import chess
import pytest

from twin.errors import IllegalMoveError, PlanError, TwinError
from twin.core.hop import slide_obstacles
from twin.core.plan import Step, apply_steps, plan_move

from playouts import CRAFTED_FENS, random_playout_positions

S = chess.parse_square
P = chess.Piece.from_symbol


def plan(fen: str, uci: str) -> list[Step]:
    return plan_move(chess.Board(fen), chess.Move.from_uci(uci))


def test_quiet_moves() -> None:
    assert plan(chess.STARTING_FEN, "e2e4") == [Step("slide", P("P"), S("e2"), S("e4"))]
    assert plan(chess.STARTING_FEN, "g1f3") == [Step("hop", P("N"), S("g1"), S("f3"))]


def test_capture_removes_first() -> None:
    steps = plan("4k3/8/8/3p4/4P3/8/8/4K3 w - - 0 1", "e4d5")
    assert steps == [
        Step("remove", P("p"), S("d5"), None),
        Step("slide", P("P"), S("e4"), S("d5")),
    ]
    steps = plan("4k3/8/8/8/8/8/6p1/4K1N1 w - - 0 1", "g1e2")  # g2 beside the knight's path
    assert [s.kind for s in steps] == ["hop"]
    steps = plan("4k3/8/8/8/8/5p2/6p1/4K1N1 w - - 0 1", "g1f3")
    assert steps == [Step("remove", P("p"), S("f3"), None), Step("hop", P("N"), S("g1"), S("f3"))]


def test_en_passant_removes_the_passed_pawn_from_its_square() -> None:
    steps = plan("4k3/8/8/3pP3/8/8/8/4K3 w - d6 0 1", "e5d6")
    assert steps == [
        Step("remove", P("p"), S("d5"), None),
        Step("slide", P("P"), S("e5"), S("d6")),
    ]
    steps = plan("4k3/8/8/8/3PpP2/8/8/4K3 b - d3 0 1", "e4d3")
    assert steps[0] == Step("remove", P("P"), S("d4"), None)
    assert steps[1].source == S("e4") and steps[1].target == S("d3")


def test_castling_king_then_rook_hop() -> None:
    fen = "r3k2r/8/8/8/8/8/8/R3K2R w KQkq - 0 1"
    assert plan(fen, "e1g1") == [
        Step("slide", P("K"), S("e1"), S("g1")),
        Step("hop", P("R"), S("h1"), S("f1")),
    ]
    assert plan(fen, "e1c1") == [
        Step("slide", P("K"), S("e1"), S("c1")),
        Step("hop", P("R"), S("a1"), S("d1")),
    ]
    black = fen.replace(" w ", " b ")
    assert plan(black, "e8g8")[1] == Step("hop", P("r"), S("h8"), S("f8"))
    assert plan(black, "e8c8")[1] == Step("hop", P("r"), S("a8"), S("d8"))


def test_promotion_uses_a_reserve_piece() -> None:
    fen = "1r2k3/2P5/8/8/8/8/8/3K4 w - - 0 1"
    assert plan(fen, "c7c8q") == [
        Step("remove", P("P"), S("c7"), None),
        Step("place_reserve", P("Q"), None, S("c8")),
    ]
    assert plan(fen, "c7b8n") == [
        Step("remove", P("r"), S("b8"), None),
        Step("remove", P("P"), S("c7"), None),
        Step("place_reserve", P("N"), None, S("b8")),
    ]
    steps = plan("4k3/8/8/8/8/8/5p2/3K2R1 b - - 0 1", "f2g1r")
    assert [s.kind for s in steps] == ["remove", "remove", "place_reserve"]
    assert steps[-1] == Step("place_reserve", P("r"), None, S("g1"))


def test_hop_is_decided_on_the_board_at_each_step() -> None:
    # After 0-0 the rook's slide to f1 would pass over the king's new square g1.
    board = chess.Board("r3k2r/8/8/8/8/8/8/R3K2R w KQkq - 0 1")
    pieces = board.piece_map()
    assert slide_obstacles(pieces, S("h1"), S("f1")) == []  # before the king moves
    assert plan_move(board, chess.Move.from_uci("e1g1"))[1].kind == "hop"


def test_plan_leaves_the_board_unchanged() -> None:
    board = chess.Board("r3k2r/8/8/8/8/8/8/R3K2R w KQkq - 0 1")
    before = board.fen()
    plan_move(board, chess.Move.from_uci("e1c1"))
    assert board.fen() == before


def test_illegal_move_raises() -> None:
    with pytest.raises(IllegalMoveError, match="e2e5"):
        plan_move(chess.Board(), chess.Move.from_uci("e2e5"))


def test_apply_steps_rejects_steps_that_do_not_fit() -> None:
    start = chess.Board().piece_map()
    bad = [
        [Step("slide", P("P"), S("e3"), S("e4"))],  # nothing on e3
        [Step("slide", P("N"), S("e2"), S("e4"))],  # a pawn on e2, not a knight
        [Step("slide", P("P"), S("e2"), S("e7"))],  # e7 occupied
        [Step("place_reserve", P("Q"), None, S("d1"))],  # d1 occupied
        [Step("slide", P("P"), S("e2"), None)],  # only a removal goes to the box
        [Step("remove", P("P"), S("e2"), S("e4"))],  # a removal goes to the box
        [Step("jump", P("P"), S("e2"), S("e4"))],  # type: ignore[arg-type]
    ]
    for steps in bad:
        with pytest.raises(PlanError) as info:
            apply_steps(start, steps)
        assert isinstance(info.value, TwinError)
    assert apply_steps(start, []) == start


def assert_plans_reproduce_python_chess(positions: list[chess.Board]) -> set[tuple[str, ...]]:
    """Check apply_steps(plan) == python-chess for every legal move; return the kind sequences."""
    shapes = set()
    for board in positions:
        pieces = board.piece_map()
        for move in board.legal_moves:
            steps = plan_move(board, move)
            after = board.copy(stack=False)
            after.push(move)
            assert apply_steps(pieces, steps) == after.piece_map(), (board.fen(), move.uci())
            shapes.add(tuple(step.kind for step in steps))
    return shapes


def test_apply_steps_matches_python_chess_on_random_and_crafted_positions() -> None:
    positions = random_playout_positions(seed=5, games=25) + [chess.Board(fen) for fen in CRAFTED_FENS]
    shapes = assert_plans_reproduce_python_chess(positions)
    assert {
        ("slide",),
        ("hop",),
        ("remove", "slide"),
        ("remove", "hop"),
        ("slide", "hop"),
        ("remove", "place_reserve"),
        ("remove", "remove", "place_reserve"),
    } <= shapes


def test_apply_steps_matches_python_chess_on_fischer_games(fischer_positions) -> None:
    positions = [board for game in fischer_positions for board in game[:-1]]  # before each move
    assert len(positions) > 500
    assert_plans_reproduce_python_chess(positions)
