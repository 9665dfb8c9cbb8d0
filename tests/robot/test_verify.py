"""Tests of twin.robot.verify: checking a position from the simulator's truth."""

from __future__ import annotations

import chess
import mujoco
import numpy as np
import pytest

from twin import config
from twin.core import motion_config
from twin.robot.registry import PieceRegistry
from twin.robot.sim_setup import prepare_scene
from twin.robot.verify import in_capture_box, piece_positions, verify_position


@pytest.fixture
def scene(start_scene):
    return prepare_scene(start_scene)


def _shift(scene, name: str, offset) -> None:
    body = scene.model.body(scene.piece_body(name))
    adr = scene.model.jnt_qposadr[body.jntadr[0]]
    scene.data.qpos[adr:adr + 3] += offset
    mujoco.mj_forward(scene.model, scene.data)


def test_the_start_position_as_built_passes(scene) -> None:
    registry = PieceRegistry.from_scene(scene)
    before = piece_positions(scene)
    assert set(before) == {p.name for p in scene.placements}
    result = verify_position(scene, registry, chess.Board(), before, handled=set())
    assert result.success and result.problems == []
    assert result.max_displacement_mm == pytest.approx(0.0)
    assert result.to_dict()["displaced_mm"] == {}


def test_a_pushed_piece_and_a_wrong_bookkeeping_are_reported(scene) -> None:
    registry = PieceRegistry.from_scene(scene)
    before = piece_positions(scene)
    push = motion_config.DISPLACEMENT_TOLERANCE + 0.003
    _shift(scene, "Pd2", [push, 0.0, 0.0])
    expected = chess.Board()
    expected.push_uci("e2e4")  # the registry was not told: the bookkeeping disagrees
    result = verify_position(scene, registry, expected, before, handled=set())
    assert not result.success
    assert any("bookkeeping" in p for p in result.problems)
    assert result.displaced_mm["Pd2"] == pytest.approx(push * 1000, abs=0.1)
    assert any("Pd2 was pushed" in p for p in result.problems)


def test_a_handled_piece_off_its_square_centre_is_reported(scene) -> None:
    registry = PieceRegistry.from_scene(scene)
    before = piece_positions(scene)
    off = motion_config.PLACE_TOLERANCE + 0.002
    _shift(scene, "Pe2", [0.0, off, 0.0])
    result = verify_position(scene, registry, chess.Board(), before, handled={"Pe2"})
    assert result.placement_errors_mm["Pe2"] == pytest.approx(off * 1000, abs=0.5)
    assert any("off the centre of e2" in p for p in result.problems)
    assert "Pe2" not in result.displaced_mm  # a handled piece is not "displaced"
    assert result.off_centre_mm == {"Pe2": result.placement_errors_mm["Pe2"]}
    assert result.position_holds  # on its square, upright: the position is the one meant
    _shift(scene, "Pd2", [motion_config.DISPLACEMENT_TOLERANCE + 0.003, 0.0, 0.0])
    result = verify_position(scene, registry, chess.Board(), before, handled={"Pe2"})
    assert "Pe2" in result.off_centre_mm and "Pd2" in result.displaced_mm
    assert result.position_holds  # a neighbour pushed, still on d2
    _shift(scene, "Pd2", [0.03, 0.0, 0.0])  # pushed on to e2, off its own square
    result = verify_position(scene, registry, chess.Board(), before, handled={"Pe2"})
    assert not result.position_holds


def test_the_capture_box() -> None:
    cx, cy = config.CAPTURE_BOX_CENTRE
    assert in_capture_box(np.array([cx, cy, 0.01]))
    assert not in_capture_box(np.array([cx + config.CAPTURE_BOX_SIZE[0], cy, 0.01]))
    assert not in_capture_box(np.array([cx, cy, config.CAPTURE_BOX_SIZE[2] + 0.01]))



def test_a_captured_piece_beside_the_box_spoils_nothing_but_one_on_a_square_does(scene) -> None:
    from twin.board_geometry import square_centre_world

    registry = PieceRegistry.from_scene(scene)
    del registry.on_board[chess.D7]  # the bookkeeping of a capture of the pawn on d7
    registry.captured.append("pd7")
    expected = chess.Board()
    expected.remove_piece_at(chess.D7)
    before = piece_positions(scene)
    pd7 = before["pd7"]
    beside = (config.CAPTURE_BOX_CENTRE[0] + config.CAPTURE_BOX_SIZE[0],
              config.CAPTURE_BOX_CENTRE[1])  # on the table, off the box and the board
    _shift(scene, "pd7", [beside[0] - pd7[0], beside[1] - pd7[1], 0.0])
    result = verify_position(scene, registry, expected, before, handled={"pd7"})
    assert result.problems == ["captured pd7 is not in the capture box (off the squares)"]
    assert set(result.outside_box_mm) == {"pd7"} and result.position_holds
    h4 = square_centre_world(chess.H4, scene.config.board_pose)
    now = scene.piece_pose("pd7")[0]
    _shift(scene, "pd7", [h4[0] - now[0], h4[1] - now[1], 0.0])  # on a square: in the way
    result = verify_position(scene, registry, expected, before, handled={"pd7"})
    assert any("(over h4)" in p for p in result.problems)
    assert result.outside_box_mm == {} and not result.position_holds
