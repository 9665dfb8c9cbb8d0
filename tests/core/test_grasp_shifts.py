"""Tests of twin.core.grasp_shifts: the benchmark's shift geometry, directions and conditions."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin import config
from twin.core.grasp_shifts import (DIRECTIONS, Condition, ShiftError, base_radius,
                                    check_on_board, conditions, edge_shift, shift_distance,
                                    shift_vector, target_square)
from twin.core.piece_collision import piece_collision


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_edge_puts_the_base_tangent_to_the_square_edge(piece_type: int) -> None:
    # the collision base disk (what physics touches) is the SPEC's base width
    assert piece_collision(piece_type)[0].size[0] == pytest.approx(base_radius(piece_type))
    for direction, unit in DIRECTIONS.items():
        offset = shift_vector("edge", direction, piece_type)
        reach = np.abs(offset) + base_radius(piece_type) * np.abs(unit)
        assert float(np.max(reach)) == pytest.approx(config.SQUARE_SIZE / 2)
    assert shift_distance("halfway", piece_type) == pytest.approx(edge_shift(piece_type) / 2)


def test_the_paper_pieces_shift_by_their_own_edges() -> None:
    assert edge_shift(chess.PAWN) == pytest.approx(0.015)
    assert edge_shift(chess.KING) == pytest.approx(0.005)
    assert shift_distance(7.5, chess.KING) == pytest.approx(0.0075)
    assert shift_distance("centre", chess.KING) == 0.0
    assert shift_vector("edge", "up", chess.PAWN)[1] > 0  # up is +y, away from the base


@pytest.mark.parametrize("bad", ["middle", -1.0, float("nan")])
def test_bad_shifts_are_refused(bad) -> None:
    with pytest.raises(ShiftError):
        shift_distance(bad, chess.PAWN)


def test_a_shift_off_the_board_is_refused_and_the_edge_is_not() -> None:
    check_on_board(chess.A1, shift_vector("edge", "left", chess.KING), chess.KING)
    with pytest.raises(ShiftError, match="off the board"):
        check_on_board(chess.A1, shift_vector(60.0, "left", chess.PAWN), chess.PAWN)
    with pytest.raises(ShiftError, match="off the board"):
        conditions(["pawn"], ["h8"], [70.0], ["up"])


def test_the_paper_protocol_has_72_conditions_with_unique_names() -> None:
    conds = conditions(config.GRASP_PIECES, config.GRASP_SQUARES, config.GRASP_SHIFTS,
                       config.GRASP_DIRECTIONS)
    assert len(conds) == 2 * 4 * (1 + 2 * 4)
    assert len({c.key for c in conds}) == len(conds)
    assert Condition("king", "h8", 7.5, "left").key == "king_h8_7.5mm_left"


@pytest.mark.parametrize("piece, square, message", [
    ("wizard", "a1", "unknown piece"), ("pawn", "i9", "unknown square")])
def test_unknown_names_are_refused(piece, square, message) -> None:
    with pytest.raises(ShiftError, match=message):
        conditions([piece], [square], ["centre"], ["up"])


def test_pieces_are_carried_to_the_diagonal_neighbour_towards_the_centre() -> None:
    assert [chess.square_name(target_square(chess.parse_square(s)))
            for s in ("a1", "a8", "h1", "h8", "d4")] == ["b2", "b7", "g2", "g7", "e5"]
