"""Tests of twin.game.reaction: the SPEC's gesture rule on crafted evaluations."""

import math

import chess
import pytest

from twin.game.reaction import probability_change, reaction
from twin.game.engine import Evaluation
from twin.robot.gestures import GESTURES

#: The SPEC's slope, written out (not read from config), so a changed constant fails here.
SLOPE = 0.00368


def _ev(cp=None, mate=None):
    return Evaluation(cp=cp, mate=mate, pv=(), depth=14, seconds=0.5)


def _cp_for_gain(points):
    """The real-valued cp (from 0 cp) at which White's probability has risen by ``points``."""
    p = 50.0 + points
    return math.log(p / (100.0 - p)) / SLOPE


EVEN = _ev(0)


@pytest.mark.parametrize("points, below, at_or_above", [(5, None, "look"), (10, "look", "shake")])
def test_gains_of_five_and_ten_points_are_the_boundaries(points, below, at_or_above):
    boundary = _cp_for_gain(points)
    assert reaction(EVEN, _ev(math.floor(boundary)), chess.WHITE) == below
    assert reaction(EVEN, _ev(math.ceil(boundary)), chess.WHITE) == at_or_above


def test_a_loss_of_five_points_or_more_is_a_nod():
    boundary = -_cp_for_gain(5)  # White's probability 45 %
    assert reaction(EVEN, _ev(math.ceil(boundary)), chess.WHITE) is None  # lost under 5
    assert reaction(EVEN, _ev(math.floor(boundary)), chess.WHITE) == "nod"
    assert reaction(EVEN, _ev(-1000), chess.WHITE) == "nod"


def test_small_changes_get_no_gesture():
    assert reaction(_ev(30), _ev(10), chess.WHITE) is None
    assert reaction(_ev(30), _ev(60), chess.WHITE) is None
    assert probability_change(_ev(30), _ev(30), chess.WHITE) == pytest.approx(0.0)


def test_the_robot_playing_black_sees_the_opposite_change():
    gift_to_black = _ev(-200)  # White-pov score fell by 200 cp: Black gained
    assert reaction(EVEN, gift_to_black, chess.BLACK) == "shake"
    assert reaction(EVEN, gift_to_black, chess.WHITE) == "nod"
    assert probability_change(EVEN, gift_to_black, chess.BLACK) == pytest.approx(
        -probability_change(EVEN, gift_to_black, chess.WHITE))


@pytest.mark.parametrize("before, after", [
    (_ev(0), _ev(mate=3)),  # the human walked into a mate
    (_ev(mate=-2), _ev(0)),
    (_ev(0), _ev(3000)),  # |cp| >= 3000 on either side: no gesture
    (_ev(-3000), _ev(0)),
])
def test_mate_scores_and_lopsided_positions_get_no_gesture(before, after):
    assert probability_change(before, after, chess.WHITE) is None
    assert reaction(before, after, chess.WHITE) is None
    assert reaction(before, after, chess.BLACK) is None


def test_just_under_three_thousand_still_counts():
    assert reaction(_ev(2999), _ev(0), chess.WHITE) == "nod"


def test_every_reaction_is_a_gesture_the_robot_can_perform():
    made = {reaction(EVEN, _ev(cp), color) for cp in range(-2900, 2901, 25)
            for color in chess.COLORS} - {None}
    assert made == {"shake", "look", "nod"} and made <= set(GESTURES)
