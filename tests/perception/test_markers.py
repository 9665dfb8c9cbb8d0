"""ArUco marker detection and marker poses (twin.perception.markers) on synthetic hover images."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from hover_board import K, MOVED, NOMINAL, hover_camera, render, true_marker_centres
from twin import board_geometry, config
from twin.perception import markers, projection


@pytest.mark.parametrize("pose", [NOMINAL, MOVED], ids=["nominal", "moved"])
def test_detected_ids_and_corners_match_projection(pose):
    T = hover_camera()
    detections = markers.detect_markers(render(pose, T))
    assert sorted(detections) == sorted(config.MARKER_IDS.values())
    truth = projection.project_board(pose, K, T).markers_px
    for mid, corners in detections.items():
        assert corners.shape == (4, 2)
        assert np.abs(corners - truth[mid]).max() < 1.0
        assert np.abs(corners - truth[mid]).max() < 0.1  # with the edge refinement


def test_opencv_corners_without_edge_refinement_are_near():
    T = hover_camera()
    raw = markers.detect_markers(render(MOVED, T), refine_edges=False)
    truth = projection.project_board(MOVED, K, T).markers_px
    assert sorted(raw) == sorted(config.MARKER_IDS.values())
    for mid, corners in raw.items():
        assert np.abs(corners - truth[mid]).max() < 2.0


def test_detect_accepts_gray_and_drops_foreign_ids():
    T = hover_camera()
    img = render(NOMINAL, T)[..., 0].copy()
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.ARUCO_DICT))
    img[300:360, 600:660] = 255
    img[310:350, 610:650] = cv2.aruco.generateImageMarker(dictionary, 17, 40, borderBits=1)
    assert sorted(markers.detect_markers(img)) == [1, 2, 3, 4]


def test_marker_pose_recovers_centre_and_object_points_order():
    T = hover_camera()
    pose = NOMINAL
    world = board_geometry.board_to_world(board_geometry.marker_corners_board(1), pose)
    corners_px = projection.project_points(world, K, T)
    rvec, tvec = markers.marker_pose(corners_px, K)
    centre_world = projection.camera_to_world(tvec, T)
    assert np.allclose(centre_world, true_marker_centres(pose)[1], atol=1e-6)
    corners3d = markers.marker_corners_in_world({1: corners_px}, K, T)[1]
    assert np.allclose(corners3d, world, atol=1e-6)
    obj = markers.marker_object_points()
    h = config.MARKER_SIZE / 2
    assert np.allclose(obj, [[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]])
