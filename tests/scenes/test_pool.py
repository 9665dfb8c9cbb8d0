"""The piece-pool scene: one compiled scene posed for any position by setting free joints."""

from __future__ import annotations

import math

import chess
import numpy as np
import pytest

from twin import board_geometry, config
from twin.errors import InvalidFenError
from twin.scenes import placement
from twin.scenes.builder import (PARKED_GROUP, PIECE_GROUP, POOL_COUNTS, POOL_PARK_Z, SceneConfig,
                                 build_scene, piece_body_name, pool_parking)
from twin.scenes.pool import pose_pool

ITALIAN = "r1bqkb1r/pppp1ppp/2n2n2/4p3/2B1P3/5N2/PPPP1PPP/RNBQK2R w KQkq - 4 4"


@pytest.fixture(scope="module")
def pool_scene():
    return build_scene(SceneConfig(pool=True, reserve=False, offscreen=(320, 180)))


def _on_board(scene, placements, pose):
    for place in placements:
        body = scene.data.body(piece_body_name(place.name))
        assert np.allclose(body.xpos[:2], place.xy, atol=1e-9)
        assert body.xpos[2] == pytest.approx(pose.z)
        on = board_geometry.world_to_board(body.xpos, pose)[:2]
        assert board_geometry.square_at_board(on) == place.square
        assert scene.model.geom(f"{piece_body_name(place.name)}_visual").group[0] == PIECE_GROUP


def test_pool_holds_the_counts():
    parked = pool_parking()
    assert len(parked) == 2 * sum(POOL_COUNTS.values())
    assert len({p.name for p in parked}) == len(parked)
    xy = np.array([p.xy for p in parked])
    gaps = np.linalg.norm(xy[:, None] - xy[None], axis=-1) + np.eye(len(xy))
    assert gaps.min() >= 0.05  # parked pieces do not touch
    sx, sy = config.TABLE_SIZE
    assert np.all(np.abs(xy[:, 0]) < sx / 2)
    assert np.all(np.abs(xy[:, 1] - config.TABLE_CENTRE_Y) < sy / 2)


def test_built_pool_scene_shows_its_fen(pool_scene):
    assert pool_scene.board.board_fen() == chess.Board().board_fen()
    on_board = [p for p in pool_scene.placements if p.square is not None]
    assert len(on_board) == 32
    assert all(p.name.startswith("pool_") for p in on_board)
    _on_board(pool_scene, on_board, config.BoardPose())


def test_pose_pool_reposes_and_parks(pool_scene):
    pose = config.BoardPose(x=0.01, y=0.41, yaw=math.radians(2.0))
    places = placement.place_pieces(chess.Board(ITALIAN), pose,
                                    offsets={chess.E4: (0.003, -0.002)}, yaws={chess.C6: 1.0})
    posed = pose_pool(pool_scene, ITALIAN, places, pose)
    assert pool_scene.board.fen() == ITALIAN
    assert {p.square for p in posed} == set(chess.Board(ITALIAN).piece_map())
    for p, q in zip(posed, places):
        assert (p.square, p.piece, p.xy, p.yaw) == (q.square, q.piece, q.xy, q.yaw)
    _on_board(pool_scene, posed, pose)
    knight = next(p for p in posed if p.square == chess.C6)
    body = pool_scene.data.body(piece_body_name(knight.name))
    yaw = math.atan2(body.xmat[3], body.xmat[0])
    assert math.isclose(math.remainder(yaw - knight.yaw, 2 * math.pi), 0.0, abs_tol=1e-9)
    used = {p.name for p in posed}
    for parked in pool_parking():
        if parked.name in used:
            continue
        name = piece_body_name(parked.name)
        assert pool_scene.data.body(name).xpos[2] == pytest.approx(POOL_PARK_Z)
        assert pool_scene.model.geom(f"{name}_visual").group[0] == PARKED_GROUP


def test_pose_pool_empty_board_and_back(pool_scene):
    posed = pose_pool(pool_scene, "8/8/8/8/8/8/8/8 w - - 0 1")
    assert posed == []
    groups = [pool_scene.model.geom(f"{piece_body_name(p.name)}_visual").group[0]
              for p in pool_parking()]
    assert set(groups) == {PARKED_GROUP}
    assert len(pose_pool(pool_scene, chess.Board())) == 32


def test_pose_pool_refuses_what_it_cannot_hold(pool_scene):
    with pytest.raises(InvalidFenError, match="3 white queens"):
        pose_pool(pool_scene, "QQQ5/5k2/8/3K4/8/8/8/8 w - - 0 1")
    with pytest.raises(InvalidFenError):
        pose_pool(pool_scene, "not a fen")


def test_pose_pool_needs_a_pool_scene(start_scene):
    with pytest.raises(ValueError, match="pool=True"):
        pose_pool(start_scene, chess.Board())
