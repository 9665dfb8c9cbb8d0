"""The `twin` command line: outputs, and one-line errors for bad input."""

import json

import chess
import cv2
import mujoco
import numpy as np
import pytest

from twin import config
from twin.cli import EXIT_ERROR, main


def _error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err  # one line, no traceback
    assert lines[0].startswith("twin: error: ")
    return lines[0]


def test_render_writes_a_png_and_its_camera(tmp_path, capsys):
    out = tmp_path / "sub" / "ready.png"
    assert main(["render", "--fen", "startpos", "--view", "ready", "--width", "160",
                 "--height", "90", "--out", str(out), "--seed", "1",
                 "--camera-out", str(tmp_path / "cam.json")]) == 0
    image = cv2.imread(str(out))
    assert image.shape == (90, 160, 3)
    assert image.std() > 10  # not a blank frame
    camera = json.loads((tmp_path / "cam.json").read_text())
    assert camera["width"] == 160 and camera["height"] == 90
    K = np.array(camera["K"])
    assert np.isclose(K[1, 1], 45 / np.tan(np.radians(config.CAMERA_FOVY_DEG) / 2))
    T = np.array(camera["T_world_cam"])
    assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-9)
    assert T[2, 2] < 0  # the ready view looks down at the board


def test_scene_command_writes_loadable_mjcf(tmp_path, capsys):
    fen = "4k3/8/8/8/8/8/4P3/4K3 w - - 0 1"
    assert main(["scene", "--fen", fen, "--out", str(tmp_path / "s")]) == 0
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "s" / "scene.xml"))
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "piece_Pe2") >= 0
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "piece_Pd2") < 0


def test_assets_info_json_reports_measured_dimensions(capsys):
    assert main(["assets", "info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["board"]["size_m"] == config.BOARD_SIZE
    assert info["markers"]["ids"] == config.MARKER_IDS
    for piece_type, (height, width) in config.PIECE_DIMENSIONS.items():
        piece = info["pieces"][chess.piece_name(piece_type)]
        assert abs(piece["height_m"] - height) < 0.001
        assert abs(piece["base_width_m"] - width) < 0.001


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["render", "--fen", "rnbqkbnr/pppppppp/9/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1"], "invalid FEN"),
        (["render", "--view", "sideways"], "unknown view 'sideways'"),
        (["render", "--width", "0"], "image size"),
        (["render", "--width", "wide"], "invalid int value"),
    ],
)
def test_bad_render_arguments_get_one_line_errors(argv, needle, tmp_path, capsys):
    assert main(argv + ["--out", str(tmp_path / "x.png")]) == EXIT_ERROR
    assert needle in _error_line(capsys)
    assert not (tmp_path / "x.png").exists()


def test_unwritable_output_is_named(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["render", "--out", str(blocker / "x.png")]) == EXIT_ERROR
    assert "cannot write" in _error_line(capsys)
    assert blocker.read_text() == "not a folder"


def test_missing_panda_model_is_named(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("TWIN_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("TWIN_OFFLINE", "1")
    monkeypatch.delenv("TWIN_PANDA_DIR", raising=False)
    monkeypatch.delenv("MENAGERIE_ROOT", raising=False)
    assert main(["render", "--out", str(tmp_path / "x.png")]) == EXIT_ERROR
    assert "Panda model" in _error_line(capsys)
    assert main(["render", "--panda", str(tmp_path / "nowhere"), "--out",
                 str(tmp_path / "x.png")]) == EXIT_ERROR
    assert "no Panda model at" in _error_line(capsys)
