"""The real sets' renderer: the domain in the scene, the piece-square layouts and yaws in the
scene, pixels of turned pieces, and the game renderer's positions.

Small renders (480 x 270 and less).
"""

from __future__ import annotations

import math

import chess
import cv2
import numpy as np
import pytest

from twin import board_geometry
from twin.core import piece_square_protocol as protocol
from twin.datagen.errors import RealSetError
from twin.datagen.real_domain import REAL_DOMAIN
from twin.datagen.real_render import RealSetRenderer
from twin.perception import crops
from twin.perception.projection import project_board
from twin.scenes.builder import piece_body_name

W, H = 480, 270


@pytest.fixture(scope="module")
def renderer():
    with RealSetRenderer("piece-square", W, H, seed=3) as r:
        yield r


def test_domain_is_applied_to_the_scene(renderer):
    m = renderer.scene.model
    assert np.allclose(m.mat_rgba[m.mat("piece_black").id][:3], REAL_DOMAIN.black_rgb)
    assert np.allclose(m.mat_rgba[m.mat("board").id][:3], REAL_DOMAIN.board_rgb)
    key = m.light("key").id
    assert m.light_castshadow[key]
    colour = m.light_diffuse[key] / m.light_diffuse[key].max()
    assert colour[2] < 0.6 * colour[0]  # 2,600 K: far warmer than the generator's 3,000 K+
    assert not m.light_active[m.light("ceiling").id]
    assert m.vis.headlight.ambient[0] == pytest.approx(REAL_DOMAIN.ambient)


# ------------------------------------------------------------------------------------------
# Piece-square photos: layouts and yaws in the scene, pixels
# ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["img_C0_R0_r0.png", "img_C3_R2_r1.png", "img_C7_R3_r4.png",
                                  "img_C5_R1_r3.png"])
def test_pieces_stand_on_the_labelled_squares_turned_by_the_protocol(renderer, name):
    board = renderer.pose_layout(name)
    fen, yaws = protocol.label_for_image(name)
    assert board.board_fen() == fen
    pose = renderer.pose
    seen = {}
    for start_square, place in renderer._start.items():
        body = renderer.scene.data.body(piece_body_name(place.name))
        xy_board = board_geometry.world_to_board(body.xpos, pose)[:2]
        square = board_geometry.square_at_board(xy_board)
        centre = board_geometry.square_centre_board(square)
        assert np.allclose(xy_board, centre, atol=1e-9)  # on the square centre
        assert body.xpos[2] == pytest.approx(pose.z)
        R = body.xmat.reshape(3, 3)
        yaw = math.atan2(R[1, 0], R[0, 0]) - pose.yaw
        facing = 0.0 if place.piece.color == chess.WHITE else math.pi
        error = math.remainder(yaw - facing - math.radians(yaws[square]), 2 * math.pi)
        assert abs(error) < 1e-6, (chess.square_name(square), yaws[square])
        seen[square] = place.piece
    assert seen == chess.BaseBoard(fen).piece_map()


def test_turned_knights_change_their_pixels_and_still_pawns_do_not(renderer):
    record = renderer.camera_record()
    geometry = project_board(renderer.pose, np.array(record["K"]), np.array(record["T_world_cam"]))
    tops = {}
    for k in (0, 1):
        name = f"img_C0_R0_r{k}.png"
        renderer.pose_layout(name)
        rgb = cv2.cvtColor(renderer.render(name), cv2.COLOR_BGR2RGB)
        smooth = cv2.GaussianBlur(rgb, (0, 0), 1.5).astype(np.float32)  # average out the noise
        tops[k] = crops.piece_top_view(smooth, geometry)

    def change(square: chess.Square) -> np.ndarray:
        return np.abs(crops.piece_crop(tops[0], square) - crops.piece_crop(tops[1], square))

    board = protocol.layout(0, 0)
    assert board.piece_at(chess.B1).piece_type == chess.KNIGHT
    assert board.piece_at(chess.A2).piece_type == chess.PAWN
    knight, pawn = change(chess.B1), change(chess.A2)
    assert knight.mean() > 2 * pawn.mean()
    assert np.percentile(knight, 99) > 3 * np.percentile(pawn, 99)


def test_game_renderer_puts_the_position_on_the_board():
    with RealSetRenderer("game", 160, 90) as r:
        fen = "r1bqkbnr/pppp1ppp/2n5/1B2p3/4P3/5N2/PPPP1PPP/RNBQK2R b KQkq - 3 3"
        board = r.pose_position(fen)
        placed = {}
        for place in r.scene.placements:
            xy = board_geometry.world_to_board(r.scene.data.body(piece_body_name(place.name)).xpos,
                                               r.pose)[:2]
            square = board_geometry.square_at_board(xy)
            assert np.allclose(xy, board_geometry.square_centre_board(square), atol=1e-9)
            placed[square] = place.piece
        assert placed == board.piece_map()
        with pytest.raises(RealSetError):
            r.pose_layout("img_C0_R0_r0.png")

