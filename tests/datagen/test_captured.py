"""Tests of twin.datagen.captured: the captured pieces that stand beside the board."""

from __future__ import annotations

import math
from dataclasses import replace

import chess
import numpy as np
import pytest

from twin import config
from twin.datagen.captured import SIDES, captured_pieces, draw_captured
from twin.datagen.domains import domain_ranges
from twin.datagen.randomize import Ranges, draw_params

#: White has lost both knights, a bishop and three pawns; Black a knight, a bishop and three
#: pawns, one of which it promoted to a second queen (so two pawns are captured, no queen).
MIDGAME = "r3kb1r/ppp2pp1/2n5/3q4/3q4/8/PPPP1P2/R1BQK2R w KQkq - 0 1"


def _counts(pieces):
    return sorted(p.symbol() for p in pieces)


def test_captured_pieces_are_the_starting_set_less_the_board_and_promotions_count_as_pawns():
    assert captured_pieces(chess.Board()) == {chess.WHITE: [], chess.BLACK: []}
    lost = captured_pieces(chess.Board(MIDGAME))
    assert _counts(lost[chess.WHITE]) == sorted("BNNPPP")
    assert _counts(lost[chess.BLACK]) == sorted("bnpp")


def _board_frame(pos, pose):
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = pos[0] - x, pos[1] - y
    return c * dx + s * dy, -s * dx + c * dy


def test_rows_stand_off_the_board_apart_and_clear_of_the_capture_box():
    board = chess.Board(MIDGAME)
    box_lo = np.subtract(config.CAPTURE_BOX_CENTRE, np.divide(config.CAPTURE_BOX_SIZE[:2], 2))
    box_hi = np.add(config.CAPTURE_BOX_CENTRE, np.divide(config.CAPTURE_BOX_SIZE[:2], 2))
    seen_sides = set()
    for seed in range(40):
        rng = np.random.default_rng(seed)
        pose = [rng.uniform(-0.02, 0.02), 0.40 + rng.uniform(-0.02, 0.02),
                math.radians(rng.uniform(-3, 3))]
        drawn = draw_captured(rng, board, pose, share=1.0)
        assert drawn and len(drawn) <= 10
        by_colour = {}
        for c in drawn:
            by_colour.setdefault(c.symbol.isupper(), set()).add(c.side)
            assert c.side in SIDES
        assert all(len(s) == 1 for s in by_colour.values()), "one row per colour"
        if len(by_colour) == 2:
            assert by_colour[True] != by_colour[False], "the two rows stand on two sides"
        for i, c in enumerate(drawn):
            radius = config.PIECE_DIMENSIONS[chess.Piece.from_symbol(c.symbol).piece_type][1] / 2
            bx, by = _board_frame(c.pos, pose)
            assert max(abs(bx), abs(by)) >= config.BOARD_SIZE / 2 + radius, "off the board"
            assert by > -config.BOARD_SIZE / 2, "never on the robot's side"
            inside_box = np.all(np.asarray(c.pos) + radius > box_lo) and \
                np.all(np.asarray(c.pos) - radius < box_hi)
            assert not inside_box
            for other in drawn[i + 1:]:
                kind = chess.Piece.from_symbol(other.symbol).piece_type
                r2 = config.PIECE_DIMENSIONS[kind][1] / 2
                assert math.dist(c.pos, other.pos) >= radius + r2, "pieces do not overlap"
            seen_sides.add(c.side)
    assert seen_sides == set(SIDES)


def test_no_share_draws_nothing_and_leaves_the_other_draws_as_they_were():
    rng = np.random.default_rng(5)
    state = rng.bit_generator.state
    assert draw_captured(rng, chess.Board(MIDGAME), [0.0, 0.4, 0.0], share=0.0) == []
    assert rng.bit_generator.state == state
    board = chess.Board(MIDGAME)
    robot = [draw_params(np.random.default_rng(i), board, Ranges()) for i in range(20)]
    assert all(p.captured == [] for p in robot)


def test_the_wide_domain_stands_captured_pieces_beside_the_board_in_some_images():
    board = chess.Board(MIDGAME)
    draws = [draw_params(np.random.default_rng(i), board, domain_ranges("wide"))
             for i in range(60)]
    share = sum(bool(p.captured) for p in draws) / len(draws)
    assert 0.4 < share < 0.8
    assert domain_ranges("wide").captured_share == pytest.approx(0.6)


@pytest.mark.slow
def test_captured_pieces_stand_on_the_table_and_are_labelled_as_occluders():
    from twin.datagen.frames import OCCLUDER
    from twin.datagen.sample import SampleMaker
    from twin.datagen.settings import GenerationConfig
    from twin.scenes.builder import piece_body_name

    ranges = replace(domain_ranges("wide"), captured_share=1.0, photo_share=1.0,
                     photo_elevation_deg=(60.0, 90.0))
    maker = SampleMaker(GenerationConfig(positions=1, seed=1, width=320, height=180,
                                         ranges=ranges))
    board = chess.Board(MIDGAME)
    params = draw_params(np.random.default_rng(2), board, ranges, 16 / 9)
    staged = maker.stage.apply(params, board)
    assert len(staged.beside) == len(params.captured) > 0
    assert len(staged.placements) == len(board.piece_map())
    for place, drawn in zip(staged.beside, params.captured):
        assert place.square is None and place.piece.symbol() == drawn.symbol
        z = maker.scene.data.body(piece_body_name(place.name)).xpos[2]
        assert abs(z) < 1e-6, "on the table top, not floating at the board's height"
    labels_of = maker.geom_labels(staged.placements, staged.beside)
    geoms = [maker.scene.model.geom(f"{piece_body_name(p.name)}_visual").id
             for p in staged.beside]
    assert all(labels_of[g] == OCCLUDER for g in geoms)
    sample = maker.make(0, board.fen(), "train")
    assert sample.params and '"captured":[{' in sample.params
    assert int((sample.pieces >= 0).sum()) == len(board.piece_map())
