"""Tests of twin.closedloop.trial: trials planned from the belief, scored from physics."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from twin import board_geometry
from twin.closedloop.belief import HoverCapture
from twin.closedloop.error_model import ErrorModel
from twin.closedloop.trial import score

pytestmark = pytest.mark.slow


def _place(rig, xy, quat=None) -> None:
    """Put the rig's piece at a world (x, y) (and orientation) in the simulator."""
    data = rig.scene.data
    adr = rig._piece_adr
    data.qpos[adr:adr + 2] = xy
    if quat is not None:
        data.qpos[adr + 3:adr + 7] = quat
    mujoco.mj_forward(rig.scene.model, data)


def test_a_trial_is_scored_from_where_the_piece_ends(pawn_rig) -> None:
    rig = pawn_rig
    rig._reset(0.0)
    target = board_geometry.square_centre_world(rig.target, rig.scene.config.board_pose)[:2]
    _place(rig, target)
    assert score(rig.scene, rig.name, rig.target, {}, None, "")[:2] == (True, "")
    _place(rig, target + [0.015, 0.0])  # off its target by more than the tolerance
    correct, failure, _, offset = score(rig.scene, rig.name, rig.target, {}, None, "")
    assert not correct and failure == "misplaced" and offset[0] == pytest.approx(0.015, abs=1e-6)
    tilted = np.array([math.cos(0.4), math.sin(0.4), 0.0, 0.0])  # 46 deg about x
    _place(rig, target, tilted)
    assert score(rig.scene, rig.name, rig.target, {}, None, "")[1] == "knocked_over"


def test_a_perfect_robot_that_looks_grasps_and_a_seed_repeats_the_trial(pawn_rig) -> None:
    first = pawn_rig.run(0, 3, ErrorModel.zero(), recentre=True).to_dict()
    again = pawn_rig.run(0, 3, ErrorModel.zero(), recentre=True).to_dict()
    assert first["correct"], first
    # the look found the pawn at the edge (15 mm up from a1's centre), not at the centre
    centre = board_geometry.square_centre_world(pawn_rig.condition.chess_square,
                                                pawn_rig.scene.config.board_pose)
    assert np.hypot(*(np.array(first["look"]["xy_mm"]) * 1e-3 - centre[:2] - [0, 0.015])) < 0.002
    for volatile in ("wall_s", "look_wall_s"):
        first.pop(volatile), again.pop(volatile)
    assert first == again


def test_the_belief_never_reads_the_truth(pawn_rig) -> None:
    """Move the true board (and the piece) after the localization: the robot's grasp misses."""
    rig = pawn_rig
    model, shift = rig.scene.model, np.array([0.03, 0.0])
    board = model.body("board").id
    saved_board, saved_initial = model.body_pos[board].copy(), rig._initial[0].copy()
    try:
        model.body_pos[board][:2] += shift
        rig._initial[0][rig._piece_adr:rig._piece_adr + 2] += shift
        moved = rig.run(0, 3, ErrorModel.zero(), recentre=False)
        assert not moved.correct and moved.failure in ("missed", "collided", "knocked_over")
        assert moved.belief_error[0] == pytest.approx(-shift[0], abs=0.002)  # where it was
        capture = rig.capture
        rig.capture = HoverCapture.take(rig.scene, rig.renderer)  # look again: it follows
        try:
            again = rig.run(0, 3, ErrorModel.zero(), recentre=True)
        finally:
            rig.capture = capture
        assert again.correct, again.detail
        assert np.hypot(*again.belief_error) < 0.002
    finally:
        model.body_pos[board] = saved_board
        rig._initial[0][:] = saved_initial
