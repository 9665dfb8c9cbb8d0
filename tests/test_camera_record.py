"""Tests of twin.perception.camera_record: camera files read the same everywhere."""

from __future__ import annotations

import numpy as np
import pytest

from twin.errors import CameraRecordError
from twin.perception.camera_record import board_pose, camera_matrices


def test_a_record_gives_its_matrices_and_size():
    K = [[1000.0, 0, 960], [0, 1000.0, 540], [0, 0, 1]]
    K_out, T_out, size = camera_matrices({"K": K, "T_world_cam": np.eye(4).tolist(),
                                          "width": 1920, "height": 1080}, "cam.json")
    assert np.allclose(K_out, K) and np.allclose(T_out, np.eye(4)) and size == (1920, 1080)
    K_out, T_out, size = camera_matrices({"K": K}, "cam.json", need_T=False)
    assert T_out is None and size is None


@pytest.mark.parametrize("record, problem", [
    ({"T_world_cam": np.eye(4).tolist()}, "no K"),
    ({"K": np.eye(3).tolist()}, "no T_world_cam"),
    ({"K": [[1, 2], [3, 4]], "T_world_cam": np.eye(4).tolist()}, "3x3"),
    ({"K": np.eye(3).tolist(), "T_world_cam": np.eye(3).tolist()}, "4x4"),
    ({"K": "K"}, "numbers"),
    ([1, 2, 3], "an object"),
])
def test_a_bad_record_names_its_source_and_problem(record, problem):
    with pytest.raises(CameraRecordError, match=problem) as info:
        camera_matrices(record, "my_camera.json")
    assert "my_camera.json" in str(info.value)


def test_board_pose_takes_a_mapping_or_a_list():
    assert board_pose({"x": 0.1, "y": 0.0, "yaw": 0.2, "z": 0.75}, "f").yaw == pytest.approx(0.2)
    pose = board_pose([0.1, 0.02, 0.0, 0.8], "f")
    assert (pose.x, pose.y, pose.z) == pytest.approx((0.1, 0.02, 0.8))
    with pytest.raises(CameraRecordError, match="board_pose"):
        board_pose([0.1, 0.2], "f")
