"""Tests of twin.robot.grasp_check: judging a grasp from the fingers' opening and contacts."""

from __future__ import annotations

import chess
import pytest

from twin.core import grasp_geometry, motion_config
from twin.robot.grasp_check import (
    BLOCKED_TOLERANCE,
    GraspOutcome,
    assess_grasp,
    finger_contacts,
    still_held,
)
from twin.robot.sim_setup import prepare_scene


@pytest.fixture(scope="module")
def scene(start_scene):
    return prepare_scene(start_scene)  # at rest: the fingers open, above the board


def test_the_report_names_the_finger_gap_in_mm() -> None:
    outcome = GraspOutcome("Ng1", True, 0.00349, 0.0015, 0.0057, True, True)
    assert outcome.finger_gap == pytest.approx(0.00698)
    data = outcome.to_dict()
    assert data["finger_gap_mm"] == 6.98  # the gap between the fingers: twice the joint travel
    assert data["expected_finger_gap_mm"] == [3.0, 11.4]
    assert "opening_mm" not in data and "expected_mm" not in data
    assert data["contacts"] == {"left": True, "right": True} and data["success"]


def test_a_close_with_nothing_between_the_fingers_fails(scene) -> None:
    outcome = assess_grasp(scene.model, scene.data, "Pe2", chess.PAWN, 0.0005)
    assert not outcome.success and "nothing between them" in outcome.reason
    lo = grasp_geometry.stem_opening(chess.PAWN) - motion_config.GRASP_GAP_TOLERANCE
    assert outcome.expected_min == pytest.approx(lo)
    assert f"{0.0005 * 2000:.1f} mm" in outcome.reason  # the reason speaks of the gap too


def test_fingers_stopped_too_wide_are_blocked(scene) -> None:
    hi = grasp_geometry.expected_opening(chess.PAWN) + BLOCKED_TOLERANCE
    outcome = assess_grasp(scene.model, scene.data, "Pe2", chess.PAWN, hi + 0.001)
    assert not outcome.success and "blocked" in outcome.reason
    assert outcome.expected_max == pytest.approx(hi)


def test_a_plausible_opening_without_contacts_fails(scene) -> None:
    assert finger_contacts(scene.model, scene.data, "Pe2") == (False, False)
    opening = grasp_geometry.expected_opening(chess.PAWN)
    outcome = assess_grasp(scene.model, scene.data, "Pe2", chess.PAWN, opening)
    assert not outcome.success and "do not both touch" in outcome.reason
    assert not outcome.left_contact and not outcome.right_contact


def test_a_piece_on_the_board_is_not_held(scene) -> None:
    assert not still_held(scene.model, scene.data, "Pe2", chess.PAWN)


def test_fingers_on_a_wider_part_of_the_piece_hold_it_unless_something_else_stops_them(
        scene, monkeypatch) -> None:
    from twin.robot import grasp_check

    hi = grasp_geometry.expected_opening(chess.ROOK) + BLOCKED_TOLERANCE
    wide = (hi + grasp_check.widest_opening(chess.ROOK)) / 2  # the rook's base, say
    monkeypatch.setattr(grasp_check, "finger_contacts", lambda *a: (True, True))
    monkeypatch.setattr(grasp_check, "touches_other", lambda *a: False)
    assert assess_grasp(scene.model, scene.data, "Ra1", chess.ROOK, wide).success
    too_wide = grasp_check.widest_opening(chess.ROOK) + 0.001
    assert "blocked" in assess_grasp(scene.model, scene.data, "Ra1", chess.ROOK, too_wide).reason
    monkeypatch.setattr(grasp_check, "touches_other", lambda *a: True)  # on a neighbour too
    assert "blocked" in assess_grasp(scene.model, scene.data, "Ra1", chess.ROOK, wide).reason


def test_nothing_but_the_piece_touches_the_open_fingers_of_the_start_pose(scene) -> None:
    from twin.robot.grasp_check import touches_other

    assert not touches_other(scene.model, scene.data, "Pe2")
