"""Tests of twin.scenes.placement: where each piece of a FEN stands, with jitter and facing."""

import math

import chess
import numpy as np
import pytest

from twin import board_geometry, config
from twin.errors import InvalidFenError
from twin.scenes import placement


def test_parse_fen_takes_startpos_and_names_a_bad_fen():
    assert placement.parse_fen(" startpos ") == chess.Board()
    # Any placement python-chess can read, reachable or not (two white kings).
    odd = placement.parse_fen("4k3/8/8/8/8/8/8/K3K3 w - - 0 1")
    assert len(odd.pieces(chess.KING, chess.WHITE)) == 2
    with pytest.raises(InvalidFenError, match="invalid FEN 'nope'"):
        placement.parse_fen("nope")


def test_pieces_stand_on_their_square_centres_and_face_the_opponent():
    pose = config.BoardPose(x=0.01, y=0.4, yaw=math.radians(3))
    places = placement.place_pieces(chess.Board(), pose)
    assert len(places) == 32 and len({p.name for p in places}) == 32
    for place in places:
        centre = board_geometry.square_centre_world(place.square, pose)[:2]
        np.testing.assert_allclose(place.xy, centre, atol=1e-12)
        assert place.offset == (0.0, 0.0)
        assert place.name == place.piece.symbol() + chess.square_name(place.square)
        turn = 0.0 if place.piece.color == chess.WHITE else math.pi
        assert place.yaw == pytest.approx(pose.yaw + turn)


def test_explicit_offsets_and_yaws_win_over_the_jitter():
    board = chess.Board("4k3/8/8/8/8/8/8/4K3 w - - 0 1")
    rng = np.random.default_rng(0)
    places = {p.square: p for p in placement.place_pieces(
        board, offsets={chess.E1: (0.002, -0.001)}, yaws={chess.E1: 0.1}, rng=rng,
        max_offset=0.003, max_yaw=0.5)}
    assert places[chess.E1].offset == (0.002, -0.001)
    assert places[chess.E1].yaw == pytest.approx(0.1)
    jittered = places[chess.E8]
    assert max(abs(d) for d in jittered.offset) <= 0.003 and jittered.offset != (0.0, 0.0)
    assert abs(jittered.yaw - math.pi) <= 0.5


def test_the_same_seed_gives_the_same_jitter():
    def jitter(seed):
        return placement.place_pieces(chess.Board(), rng=np.random.default_rng(seed),
                                      max_offset=0.003, max_yaw=0.2)

    assert jitter(5) == jitter(5) and jitter(5) != jitter(6)


def test_the_reserve_stands_beside_the_board_off_the_playing_area():
    reserve = placement.reserve_placements()
    assert len(reserve) == 2 * len(placement.RESERVE_TYPES)
    assert all(p.square is None for p in reserve)
    pose = config.BoardPose()
    for place in reserve:
        on_board = board_geometry.world_to_board(np.array([*place.xy, 0.0]), pose)[:2]
        assert np.abs(on_board).max() > config.BOARD_SIZE / 2  # off the board
    white = [p for p in reserve if p.piece.color == chess.WHITE]
    assert [p.piece.piece_type for p in white] == list(placement.RESERVE_TYPES)
