"""Tests of twin.scenes.builder: the composed scene, its pieces, settling and jitter."""

import chess
import mujoco
import numpy as np
import pytest

from twin import board_geometry, config
from twin.scenes.builder import (DEFAULT_OFFSCREEN, PANDA_PREFIX, TIMESTEP, SceneConfig,
                                 build_scene, build_spec, piece_body_name)
from twin.scenes.placement import RESERVE_TYPES


def test_start_position_settles_upright_and_in_place():
    scene = build_scene()
    model, data = scene.model, scene.data
    start = {p.name: scene.piece_pose(p.name)[0] for p in scene.placements}
    for _ in range(int(round(2.0 / model.opt.timestep))):
        mujoco.mj_step(model, data)
    assert np.isfinite(data.qpos).all()
    for place in scene.placements:
        pos, rot = scene.piece_pose(place.name)
        tilt = np.degrees(np.arccos(np.clip(rot[2, 2], -1.0, 1.0)))
        assert tilt < 2.0, f"{place.name} tilted by {tilt:.2f} deg"
        moved = np.linalg.norm(pos - start[place.name])
        assert moved < 0.001, f"{place.name} moved {moved * 1000:.2f} mm"


def test_pieces_follow_the_fen_with_offsets_and_face_the_opponent():
    fen = "4k3/8/8/8/8/8/8/1N2K3 w - - 0 1"
    scene = build_scene(SceneConfig(fen=fen, offsets={chess.B1: (0.004, -0.002)}, reserve=False))
    names = sorted(p.name for p in scene.placements)
    assert names == ["Ke1", "Nb1", "ke8"]
    pos, rot = scene.piece_pose("Nb1")
    expected = board_geometry.square_centre_world(chess.B1, config.BoardPose())
    assert np.allclose(pos[:2], expected[:2] + [0.004, -0.002], atol=1e-9)
    # The white knight's head (+y of the piece) faces Black; the black king is turned round.
    assert rot[:, 1] @ [0.0, 1.0, 0.0] > 0.999
    _, rot_k = scene.piece_pose("ke8")
    assert rot_k[:, 1] @ [0.0, -1.0, 0.0] > 0.999


def test_seed_jitters_pieces_reproducibly():
    a = build_scene(SceneConfig(seed=3, reserve=False)).placements
    b = build_scene(SceneConfig(seed=3, reserve=False)).placements
    c = build_scene(SceneConfig(seed=4, reserve=False)).placements
    assert a == b and a != c
    assert max(abs(d) for p in a for d in p.offset) <= 0.003 + 1e-12


def test_the_start_scene_holds_the_position_the_reserve_and_the_settings(start_scene):
    m = start_scene.model
    assert m.opt.timestep == TIMESTEP
    assert (m.vis.global_.offwidth, m.vis.global_.offheight) == DEFAULT_OFFSCREEN
    on_board = [p for p in start_scene.placements if p.square is not None]
    reserve = [p for p in start_scene.placements if p.square is None]
    assert len(on_board) == 32 and len(reserve) == 2 * len(RESERVE_TYPES)
    for place in start_scene.placements:  # a free body per piece
        assert m.body(piece_body_name(place.name)).jntnum[0] == 1
    # The arm stands in the ready pose and the gripper is open to the SPEC's width.
    gap = sum(start_scene.data.joint(PANDA_PREFIX + f).qpos[0]
              for f in ("finger_joint1", "finger_joint2"))
    assert gap == pytest.approx(config.GRIPPER_OPEN_WIDTH)
    assert start_scene.arm_qpos().shape == (7,)


def test_build_spec_parses_the_fen_and_extend_adds_to_the_spec():
    spec, board, placements = build_spec(SceneConfig(fen="4k3/8/8/8/8/8/8/4K3 w - - 0 1",
                                                     reserve=False))
    assert board.king(chess.WHITE) == chess.E1 and len(placements) == 2
    assert spec.body(piece_body_name("Ke1")) is not None
    scene = build_scene(SceneConfig(fen="4k3/8/8/8/8/8/8/4K3 w - - 0 1", reserve=False),
                        extend=lambda s: s.worldbody.add_site(name="extra", pos=[0, 0, 1]))
    assert scene.model.site("extra").id >= 0
