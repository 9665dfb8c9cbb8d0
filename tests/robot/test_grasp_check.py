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
