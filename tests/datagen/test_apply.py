"""Staging one image's parameters in the pool scene (twin.datagen.apply)."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.datagen import props
from twin.datagen.apply import Stage
from twin.datagen.randomize import Ranges, draw_params
from twin.datagen.settings import sample_seed
from twin.scenes.builder import PARKED_GROUP

pytestmark = pytest.mark.slow


def _params(index: int, board: chess.Board):
    return draw_params(np.random.default_rng(sample_seed(0, index)), board, Ranges())


def _state(scene) -> list[np.ndarray]:
    m, d = scene.model, scene.data
    return [m.body_pos.copy(), m.body_quat.copy(), m.mat_rgba.copy(), m.geom_rgba.copy(),
            m.geom_matid.copy(), m.light_pos.copy(), d.qpos.copy()]


def test_the_parameters_land_in_the_model(pool_scene):
    stage = Stage(pool_scene)
    board = chess.Board("r3k2r/8/8/3q4/8/8/8/R3K2R w KQkq - 0 1")
    params = _params(3, board)
    staged = stage.apply(params, board)
    m = pool_scene.model
    pose = params.pose()
    assert np.allclose(m.body("board").pos[:2], [pose.x, pose.y])
    assert sorted(p.square for p in staged.placements) == sorted(board.piece_map())
    assert np.allclose(m.mat_rgba[m.mat("board").id], params.materials["board"].rgba)
    table = params.materials["table"]
    assert m.geom_matid[m.geom("table").id] == m.mat(props.table_material(table.look)).id
    for slot, d in enumerate(params.distractors):
        body = m.body(props.distractor_name(slot))
        expected = d.pos if d.active else props.distractor_parking(slot)
        assert np.allclose(body.pos, expected)
    joints = stage.joint_positions()
    assert joints.shape == (9,) and np.allclose(joints[:7], staged.arm_qpos)


def test_an_image_does_not_depend_on_the_one_before(pool_scene):
    stage = Stage(pool_scene)
    a, b = chess.Board(), chess.Board("8/8/4k3/8/8/3K4/8/8 w - - 0 1")
    params = _params(1, a)
    stage.apply(params, a)
    first = _state(pool_scene)
    stage.apply(_params(2, b), b)
    assert not all(np.array_equal(x, y) for x, y in zip(first, _state(pool_scene)))
    stage.apply(params, a)
    again = _state(pool_scene)
    m = pool_scene.model
    # a parked distractor (under the table, never drawn) keeps its last turn and colour
    parked = [slot for slot, d in enumerate(params.distractors) if not d.active]
    for slot in parked:
        body, geom = m.body(props.distractor_name(slot)).id, m.geom(props.distractor_name(slot)).id
        again[1][body], again[3][geom] = first[1][body], first[3][geom]
        assert m.geom_group[geom] == PARKED_GROUP
    for x, y in zip(first, again):
        assert np.allclose(x, y, atol=1e-9)
