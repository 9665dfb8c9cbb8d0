"""Tests of twin.robot.registry: which piece body stands where as the robot moves pieces."""

from __future__ import annotations

import chess
import pytest

from twin.core.plan import Step, plan_move
from twin.errors import PlanError
from twin.robot.registry import PieceRegistry

P = chess.Piece.from_symbol
S = chess.parse_square


def small_registry() -> PieceRegistry:
    pieces = {"Pe4": P("P"), "pd5": P("p"), "Ke1": P("K"), "ke8": P("k"),
              "reserve_Q0": P("Q"), "reserve_q0": P("q")}
    on_board = {S("e4"): "Pe4", S("d5"): "pd5", S("e1"): "Ke1", S("e8"): "ke8"}
    return PieceRegistry(pieces, on_board, ["reserve_Q0", "reserve_q0"])


def test_the_registry_of_a_scene_is_its_position(start_scene) -> None:
    registry = PieceRegistry.from_scene(start_scene)
    assert registry.piece_map() == chess.Board().piece_map()
    assert registry.on_board[S("e2")] == "Pe2" and registry.captured == []
    assert registry.reserve and all(n.startswith("reserve_") for n in registry.reserve)
    assert set(registry.pieces) == {p.name for p in start_scene.placements}


def test_a_capture_moves_the_taken_piece_to_the_box() -> None:
    registry = small_registry()
    board = chess.Board("4k3/8/8/3p4/4P3/8/8/4K3 w - - 0 1")
    for step in plan_move(board, chess.Move.from_uci("e4d5")):
        registry.apply(step, registry.name_for(step))
    board.push_uci("e4d5")
    assert registry.piece_map() == board.piece_map()
    assert registry.captured == ["pd5"] and registry.on_board[S("d5")] == "Pe4"


def test_a_promotion_takes_the_first_reserve_piece_of_its_kind() -> None:
    registry = small_registry()
    assert registry.reserve_piece(P("q")) == "reserve_q0"
    step = Step("place_reserve", P("Q"), None, S("e7"))
    name = registry.name_for(step)
    assert name == "reserve_Q0"
    registry.apply(step, name)
    assert registry.reserve == ["reserve_q0"] and registry.on_board[S("e7")] == "reserve_Q0"
    with pytest.raises(PlanError, match="queen"):
        registry.reserve_piece(P("Q"))


def test_a_step_from_the_wrong_square_is_refused() -> None:
    registry = small_registry()
    with pytest.raises(PlanError, match="no N"):
        registry.name_for(Step("hop", P("N"), S("g1"), S("f3")))
    with pytest.raises(PlanError):  # a piece is there, but not that piece
        registry.name_for(Step("slide", P("Q"), S("e4"), S("e5")))


def test_a_copy_is_independent() -> None:
    registry = small_registry()
    copy = registry.copy()
    copy.apply(Step("slide", P("P"), S("e4"), S("e5")), "Pe4")
    assert S("e4") in registry.on_board and S("e5") not in registry.on_board
    assert copy.on_board[S("e5")] == "Pe4"
