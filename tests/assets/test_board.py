"""Tests of twin.assets.board: the printed texture, its squares and its ArUco markers."""

import chess
import cv2
import numpy as np

from twin import board_geometry, config
from twin.assets.board import DEFAULT_PX_PER_M, BoardColours, aruco_dictionary, board_texture


def test_texture_markers_detect_with_their_ids_and_places():
    pad = 64  # the table around the board: OpenCV misses markers at the image's very edge
    image = cv2.copyMakeBorder(board_texture(), pad, pad, pad, pad, cv2.BORDER_CONSTANT,
                               value=(128, 128, 128))
    found, ids, _ = cv2.aruco.ArucoDetector(aruco_dictionary()).detectMarkers(image)
    assert sorted(ids.ravel().tolist()) == [1, 2, 3, 4]
    half = config.BOARD_SIZE / 2
    for corners, marker_id in zip(found, ids.ravel()):
        expected = board_geometry.marker_corners_board(int(marker_id))[:, :2]
        px = np.stack([(expected[:, 0] + half), (half - expected[:, 1])], axis=1) * DEFAULT_PX_PER_M
        assert np.abs(corners[0] - pad - px).max() < 2.0


def test_a1_is_dark_and_h1_light():
    colours = BoardColours()
    image = board_texture(coordinates=False)
    half = config.BOARD_SIZE / 2

    def pixel(square):
        x, y = board_geometry.square_centre_board(square)
        return image[int((half - y) * DEFAULT_PX_PER_M), int((x + half) * DEFAULT_PX_PER_M)]

    assert tuple(pixel(chess.A1)) == colours.dark
    assert tuple(pixel(chess.H1)) == colours.light
