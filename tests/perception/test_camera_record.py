"""Tests of twin.perception.camera_record: camera files read the same everywhere."""

from __future__ import annotations

import json

import numpy as np
import pytest

from twin.errors import CameraRecordError
from twin.perception.camera_record import (board_pose, camera_matrices, read_camera_file,
                                          record_of)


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


# ------------------------------------------------------------------------------------------
# read_camera_file: a record, an export's label, one entry of a cameras.json
# ------------------------------------------------------------------------------------------
RECORD = {"K": np.eye(3).tolist(), "T_world_cam": np.eye(4).tolist(),
          "board_pose": {"x": 0.0, "y": 0.4, "yaw": 0.0, "z": 0.015}}


def _write(path, values):
    path.write_text(json.dumps(values))
    return path


def test_a_record_file_and_an_export_label_give_their_record(tmp_path):
    assert read_camera_file(_write(tmp_path / "cam.json", RECORD)) == RECORD
    label = {"fen": "8/8/8/8/8/8/8/8", "corners": [[0, 0]] * 4, "twin": RECORD}
    assert read_camera_file(_write(tmp_path / "0.json", label)) == RECORD
    with pytest.raises(CameraRecordError, match="holds one camera, not a cameras.json"):
        read_camera_file(tmp_path / "cam.json", photo_name="a.png")


def test_one_entry_of_a_cameras_json_by_name(tmp_path):
    other = dict(RECORD, board_pose=[0.1, 0.4, 0.0])
    path = _write(tmp_path / "cameras.json", {"a.png": RECORD, "b.png": other})
    assert read_camera_file(f"{path}#b.png") == other
    assert read_camera_file(path, photo_name="a.png") == RECORD
    assert read_camera_file(path, image_name="b.png") == other  # the image's own name
    assert read_camera_file(f"{path}#a.png", image_name="b.png") == RECORD  # a name wins
    with pytest.raises(CameraRecordError, match=r"holds the cameras of 2 photos: .*a\.png, b\.png"):
        read_camera_file(path)
    with pytest.raises(CameraRecordError, match="has no camera for 'c.png'"):
        read_camera_file(path, photo_name="c.png")
    with pytest.raises(CameraRecordError, match="give one"):
        read_camera_file(f"{path}#a.png", photo_name="b.png")


def test_a_file_name_with_a_hash_is_taken_whole(tmp_path):
    path = _write(tmp_path / "cam#1.json", RECORD)
    assert read_camera_file(path) == RECORD


def test_missing_unreadable_or_cameraless_files_are_named(tmp_path):
    with pytest.raises(CameraRecordError, match="camera file not found"):
        read_camera_file(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(CameraRecordError, match="not readable JSON"):
        read_camera_file(tmp_path / "bad.json")
    with pytest.raises(CameraRecordError, match="holds no camera"):
        read_camera_file(_write(tmp_path / "x.json", {"fen": "8/8/8/8/8/8/8/8"}))
    with pytest.raises(CameraRecordError, match="holds no camera"):
        record_of([1, 2], "a list")
