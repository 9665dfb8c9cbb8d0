"""Tests of twin.robot.waypoints: the Cartesian chain of every step kind (pure geometry)."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin import config
from twin.board_geometry import square_centre_world
from twin.core import grasp_geometry, motion_config, piece_shapes
from twin.core.plan import Step
from twin.robot.waypoints import (
    BOX_DROP_OFFSETS,
    Grip,
    Line,
    box_drop_xy,
    square_xy,
    step_chain,
)

P = chess.Piece.from_symbol
S = chess.parse_square


def labels(chain) -> list[str]:
    return [i.label if isinstance(i, Line) else i.action for i in chain.items]


@pytest.mark.parametrize("piece_type", chess.PIECE_TYPES)
def test_the_pad_grips_the_band_and_clears_the_base(piece_type: int) -> None:
    band = piece_shapes.grip_band(piece_type)
    low, high = grasp_geometry.pad_span(piece_type)
    assert low <= band.z_mid <= high  # the pad covers the band's middle
    assert low >= grasp_geometry.base_disk_top(piece_type)  # above the base disk
    assert grasp_geometry.grasp_height(piece_type) >= band.z_mid - 1e-12
    # Approach and place heights mirror the real robot's 0.095 m descent and slide lift.
    assert grasp_geometry.approach_height(piece_type) - grasp_geometry.grasp_height(piece_type) \
        == pytest.approx(config.GRASP_HEIGHT)
    assert motion_config.SLIDE_LIFT == pytest.approx(0.005)
    # The carried piece clears a king by at least 15 mm.
    assert motion_config.APPROACH_CLEARANCE - config.PIECE_DIMENSIONS[chess.KING][0] > 0.015
    # The fingers stop between the stem and the open width.
    assert 0 < grasp_geometry.stem_opening(piece_type) <= grasp_geometry.expected_opening(piece_type)
    assert grasp_geometry.expected_opening(piece_type) < config.GRIPPER_OPEN_WIDTH / 2
    # The chain descends exactly to that grasp height above the board, the descent of the SPEC.
    pose = config.BoardPose()
    piece = chess.Piece(piece_type, chess.WHITE)
    descend = step_chain(Step("hop", piece, S("d4"), S("d5")), "x", pose).items[0]
    assert isinstance(descend, Line) and descend.label == "descend"
    assert descend.end[2] == pytest.approx(pose.z + grasp_geometry.grasp_height(piece_type))
    assert descend.start[2] - descend.end[2] == pytest.approx(config.GRASP_HEIGHT)


def test_chains_of_every_step_kind() -> None:
    pose = config.BoardPose()
    slide = step_chain(Step("slide", P("P"), S("e2"), S("e4")), "Pe2", pose)
    assert labels(slide) == ["descend", "close", "slide", "set", "open", "lift"]
    hop = step_chain(Step("hop", P("N"), S("g1"), S("f3")), "Ng1", pose)
    assert labels(hop) == ["descend", "close", "lift", "carry", "lower", "open", "lift"]
    remove = step_chain(Step("remove", P("p"), S("d5"), None), "pd5", pose)
    assert isinstance(remove.items[-1], Grip) and remove.items[-1].action == "open"
    drop = remove.items[-2]
    assert isinstance(drop, Line) and drop.label == "carry"
    assert abs(drop.end[0] - config.CAPTURE_BOX_CENTRE[0]) < 0.05
    reserve = step_chain(Step("place_reserve", P("Q"), None, S("b8")), "reserve_Q0", pose,
                         source_xy=np.array(config.RESERVE_CENTRE))
    first = reserve.items[0]
    assert isinstance(first, Line)
    # A reserve piece is grasped on the table and carried at the board's carry height.
    assert first.end[2] == pytest.approx(grasp_geometry.grasp_height(chess.QUEEN))
    assert first.start[2] == pytest.approx(pose.z + grasp_geometry.approach_height(chess.QUEEN))
    as_hop = step_chain(Step("slide", P("Q"), S("d1"), S("d5")), "Qd1", pose, as_hop=True)
    assert as_hop.kind == "hop"


def test_a_chain_is_continuous_and_holds_the_piece_between_the_grips() -> None:
    pose = config.BoardPose()
    for chain in (step_chain(Step("slide", P("P"), S("e2"), S("e4")), "Pe2", pose),
                  step_chain(Step("hop", P("N"), S("g1"), S("f3")), "Ng1", pose)):
        lines = [i for i in chain.items if isinstance(i, Line)]
        for a, b in zip(lines, lines[1:]):
            assert np.allclose(a.end, b.start)  # each line starts where the last one ended
        assert np.allclose(chain.start, lines[0].start) and np.allclose(chain.end, lines[-1].end)
        holding = False
        for item in chain.items:
            if isinstance(item, Grip):
                holding = item.action == "close"
            else:
                assert item.holding == holding, item.label
        # Taken at the source square's centre, left at the target's.
        assert np.allclose(chain.start[:2], square_xy(chain.step.source, pose))
        assert np.allclose(chain.end[:2], square_xy(chain.step.target, pose))


def test_square_xy_follows_a_moved_board() -> None:
    moved = config.BoardPose(x=0.03, y=0.5)
    assert np.allclose(square_xy(S("a1"), moved), square_centre_world(S("a1"), moved)[:2])
    assert np.allclose(square_xy(S("h8"), moved) - square_xy(S("h8"), config.BoardPose()),
                       [0.03, 0.5 - config.BoardPose().y])


def test_captured_pieces_are_dropped_apart_in_the_box() -> None:
    drops = [box_drop_xy(i) for i in range(len(BOX_DROP_OFFSETS))]
    assert len({tuple(np.round(d, 6)) for d in drops}) == len(BOX_DROP_OFFSETS)
    assert np.allclose(box_drop_xy(len(BOX_DROP_OFFSETS)), drops[0])  # then round again
    half = np.array(config.CAPTURE_BOX_SIZE[:2]) / 2
    for d in drops:
        assert np.all(np.abs(d - np.array(config.CAPTURE_BOX_CENTRE)) < half)
    pose = config.BoardPose()
    second = step_chain(Step("remove", P("p"), S("d5"), None), "pd5", pose, captured_index=1)
    assert np.allclose(second.end[:2], box_drop_xy(1))


def test_a_reserve_piece_needs_its_position() -> None:
    with pytest.raises(ValueError, match="reserve"):
        step_chain(Step("place_reserve", P("Q"), None, S("b8")), "reserve_Q0", config.BoardPose())
