"""The board fitted to the marker corners of one photo or of a set (twin.perception.marker_fit).

Detections here are the markers' exact projections (no rendering): a fit must give back the
board they were projected from.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from twin import config
from twin.core.transforms import look_at_opencv
from twin.errors import InconsistentMarkersError, MarkersNotFoundError
from twin.perception import marker_fit
from twin.perception.marker_fit import geometry_from_markers
from twin.perception.projection import project_board

WIDTH, HEIGHT = 960, 540
K = config.CameraIntrinsics(WIDTH, HEIGHT).matrix()
T = look_at_opencv(config.READY_CAMERA_POSITION, config.READY_CAMERA_TARGET)
POSE = config.BoardPose(x=0.01, y=0.40, yaw=math.radians(2.0))
TRUTH = project_board(POSE, K, T)


def _detections(ids=(1, 2, 3, 4), shift=(0.0, 0.0)) -> dict[int, np.ndarray]:
    return {mid: TRUTH.markers_px[mid] + np.asarray(shift) for mid in ids}


def test_geometry_from_markers_needs_three():
    with pytest.raises(MarkersNotFoundError, match=r"id 3 \(h8\), 4 \(a8\)"):
        geometry_from_markers({1: np.zeros((4, 2)), 2: np.ones((4, 2))})


@pytest.mark.parametrize("use_K", [True, False], ids=["solvepnp", "homography"])
@pytest.mark.parametrize("ids", [(1, 2, 3, 4), (1, 2, 4)], ids=["four", "three"])
def test_exact_markers_give_back_the_projected_board(use_K, ids):
    fitted = geometry_from_markers(_detections(ids), K if use_K else None, WIDTH)
    np.testing.assert_allclose(fitted.grid_px, TRUTH.grid_px, atol=1e-3)
    np.testing.assert_allclose(fitted.corners_px, TRUTH.corners_px, atol=1e-3)
    assert marker_fit.marker_deviation(_detections(ids), fitted) < 1e-3


def test_a_marker_out_of_place_fits_no_board():
    found = _detections()
    found[3] = found[3] + np.array([40.0, 0.0])
    with pytest.raises(InconsistentMarkersError, match="rms"):
        geometry_from_markers(found, K, WIDTH)


def test_errors_of_one_photo_name_it():
    with pytest.raises(MarkersNotFoundError, match=r"^img_1\.png: board markers not found"):
        marker_fit.fit_photo({1: TRUTH.markers_px[1]}, K, WIDTH, "img_1.png")


def test_collecting_stops_when_every_marker_was_seen_often_enough():
    asked = []

    def detect(name):
        asked.append(name)
        return _detections()

    found = marker_fit.collect_set_detections([f"p{i}" for i in range(9)], detect, captures=3)
    assert asked == ["p0", "p1", "p2"] and list(found) == asked


def test_a_set_fit_leaves_out_the_photo_that_disagrees():
    assert marker_fit.set_tolerance(1920) == marker_fit.SET_TOLERANCE_PX
    assert marker_fit.set_tolerance(960) == pytest.approx(marker_fit.SET_TOLERANCE_PX / 2)
    found = {"a": _detections(), "b": _detections(), "c": _detections(), "moved": _detections(
        shift=(12.0, 0.0)), "blank": {}}
    geometry = marker_fit.fit_set(found, K, WIDTH, "the set")
    np.testing.assert_allclose(geometry.grid_px, TRUTH.grid_px, atol=1e-3)
    with pytest.raises(MarkersNotFoundError, match=r"^the set: fitting the board .* 1 photos"):
        marker_fit.fit_set({"only": {1: TRUTH.markers_px[1]}}, K, WIDTH, "the set")
