"""Tests of twin.robot.world_model: the belief the motion plans from."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin import config
from twin.board_geometry import square_centre_world
from twin.robot.world_model import WorldModel


def test_pieces_are_believed_at_their_square_centres_until_a_look_corrects_them() -> None:
    pose = config.BoardPose(x=0.01, y=0.41, yaw=0.02)
    world = WorldModel(pose, source="localized", compensation=(0.0055, 0.01))
    assert np.allclose(world.piece_at("Pe2", chess.E2), square_centre_world(chess.E2, pose)[:2])
    seen = world.with_piece("Pe2", (0.1, 0.3))
    assert seen.piece_at("Pe2", chess.E2).tolist() == [0.1, 0.3]
    assert world.piece_at("Pe2", chess.E2)[0] != 0.1  # the belief is not changed in place
    assert world.commanded_offset().tolist() == [0.0055, 0.01, 0.0]
    with pytest.raises(KeyError):
        world.piece_at("reserve_Q0", None)
    assert world.to_dict()["corrected_pieces"] == {}
    assert seen.to_dict()["corrected_pieces"]["Pe2"] == pytest.approx([100.0, 300.0])
