"""The real robot's data sets rendered in the twin: cameras, the CLI and manifest, names, resume,
the game set and bad input (``twin datagen piece-square`` / ``game``).

Small renders (480 x 270 and less) and a handful of photos each. The domain and the renderer
have their own tests (test_real_domain.py, test_real_render.py), and so have the photo names
(test_real_names.py).
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import cv2
import numpy as np
import pytest

from twin import config
from twin.cli import main
from twin.datagen import real_set
from twin.datagen.errors import DatasetDirError
from twin.datagen.real_domain import REAL_DOMAIN, domain_gap
from twin.datagen.real_names import game_positions
from twin.datagen.real_set import png_complete, render_game_set, render_piece_square
from twin.perception.markers import detect_markers
from twin.perception.projection import project_board

from datagen_sets import TINY_PGN

W, H = 480, 270


def _error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("twin: error: ")
    return err[0]


@pytest.fixture()
def tiny_pgn(tmp_path) -> Path:
    path = tmp_path / "tiny.pgn"
    path.write_text(TINY_PGN)
    return path


# ------------------------------------------------------------------------------------------
# Cameras
# ------------------------------------------------------------------------------------------
def test_cameras_json_puts_the_board_where_opencv_finds_the_markers(tmp_path):
    names = ["img_C0_R0_r0.png", "img_C2_R1_r2.png"]
    report = render_piece_square(tmp_path, width=W, height=H, images=names, progress=False)
    assert report.made == 2 and report.skipped == 0
    cameras = json.loads((tmp_path / real_set.CAMERAS).read_text())
    assert sorted(cameras) == names
    for name in names:
        rec = cameras[name]
        assert (rec["width"], rec["height"]) == (W, H) and rec["robot_view"] == "ready"
        K, T = np.array(rec["K"]), np.array(rec["T_world_cam"])
        assert K.shape == (3, 3) and T.shape == (4, 4)
        pose = config.BoardPose(**rec["board_pose"])
        assert pose == REAL_DOMAIN.board_pose()
        geometry = project_board(pose, K, T)
        assert geometry.inside_image(W, H)
        rgb = cv2.cvtColor(cv2.imread(str(tmp_path / name)), cv2.COLOR_BGR2RGB)
        assert rgb.shape == (H, W, 3)
        found = detect_markers(rgb)
        assert len(found) >= 2, sorted(found)  # the near markers at least, at 480 x 270
        for mid, corners in found.items():
            assert np.abs(corners - geometry.markers_px[mid]).max() < 1.0, (name, mid)
        # ... and a board 5 mm off would not fit them.
        moved = project_board(dataclasses.replace(pose, x=pose.x + 0.005), K, T)
        assert max(np.abs(c - moved.markers_px[m]).max() for m, c in found.items()) > 1.5


# ------------------------------------------------------------------------------------------
# Folders: CLI, names, manifest, resume
# ------------------------------------------------------------------------------------------
def test_cli_renders_the_chosen_photos_with_a_manifest(tmp_path, capsys):
    out = tmp_path / "ps"
    assert main(["datagen", "piece-square", "--out", str(out), "--width", "320", "--height",
                 "180", "--images", "img_C1_R2_r*.png,img_C0_R0_r0.png", "--no-progress"]) == 0
    assert "6 photos requested, 6 rendered" in capsys.readouterr().out
    expected = ["img_C0_R0_r0.png"] + [f"img_C1_R2_r{k}.png" for k in range(5)]
    assert sorted(os.listdir(out)) == sorted(expected + ["cameras.json", "manifest.json"])
    for name in expected:
        assert png_complete(out / name, 320, 180)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["kind"] == "piece-square"
    assert manifest["identity"]["domain"] == json.loads(json.dumps(REAL_DOMAIN.to_dict()))
    assert (manifest["identity"]["width"], manifest["identity"]["height"]) == (320, 180)
    assert manifest["outside_training_ranges"] == domain_gap(REAL_DOMAIN)
    assert manifest["made_by"]["command"][:3] == ["twin", "datagen", "piece-square"]
    assert "img_C1_R2_r*.png,img_C0_R0_r0.png" in manifest["made_by"]["command"]
    assert manifest["present"] == 6 and manifest["total"] == 160 and not manifest["complete"]
    # Another size into the same folder is refused; so is a folder this command did not make.
    assert main(["datagen", "piece-square", "--out", str(out), "--width", "480", "--height",
                 "270", "--images", "img_C0_R0_r0.png", "--no-progress"]) == 2
    assert "width: 320 there, 480 now" in _error_line(capsys)
    stray = tmp_path / "stray"
    stray.mkdir()
    (stray / "img_C0_R0_r1.png").write_bytes(b"not a png")
    with pytest.raises(DatasetDirError, match="no manifest.json"):
        render_piece_square(stray, width=320, height=180, images="img_C0_R0_r1.png",
                            progress=False)


def test_resume_skips_complete_photos_and_redoes_broken_ones(tmp_path):
    a, b, c = "img_C0_R0_r0.png", "img_C4_R1_r2.png", "img_C6_R3_r4.png"
    first = render_piece_square(tmp_path, width=320, height=180, images=[a, b], progress=False)
    assert first.made == 2
    stamp = (tmp_path / a).stat().st_mtime_ns
    pixels = cv2.imread(str(tmp_path / a))
    (tmp_path / b).unlink()
    blob = (tmp_path / a).read_bytes()
    (tmp_path / c).write_bytes(blob[: len(blob) // 2])  # a photo cut off mid-write
    assert not png_complete(tmp_path / c)
    made = []
    again = render_piece_square(tmp_path, width=320, height=180, images=[a, b, c],
                                progress=False, on_image=made.append)
    assert made == [b, c]
    assert (again.made, again.skipped, again.requested) == (2, 1, 3)
    assert (tmp_path / a).stat().st_mtime_ns == stamp
    assert png_complete(tmp_path / c, 320, 180)
    assert not [n for n in os.listdir(tmp_path) if ".tmp" in n]
    assert sorted(json.loads((tmp_path / "cameras.json").read_text())) == [a, b, c]
    manifest = json.loads((tmp_path / "manifest.json").read_text())
    assert [run["made"] for run in manifest["runs"]] == [2, 2]
    # The same settings render the same pixels (noise from the seed and the photo's name).
    render_piece_square(tmp_path / "again", width=320, height=180, images=[a], progress=False)
    assert np.array_equal(cv2.imread(str(tmp_path / "again" / a)), pixels)


# ------------------------------------------------------------------------------------------
# The game set
# ------------------------------------------------------------------------------------------
def test_game_set_renders_positions_with_their_labels(tiny_pgn, tmp_path):
    out = tmp_path / "g"
    report = render_game_set(out, tiny_pgn, [1], width=320, height=180,
                             images="g1_p000.png,g1_p005.png", progress=False)
    assert report.made == 2
    positions = json.loads((out / "positions.json").read_text())
    assert len(positions) == 6 and positions == game_positions(tiny_pgn, [1])
    assert sorted(json.loads((out / "cameras.json").read_text())) == ["g1_p000.png", "g1_p005.png"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["kind"] == "game" and manifest["identity"]["games"] == [1]
    assert manifest["identity"]["pgn_sha256"]
    start = cv2.imread(str(out / "g1_p000.png"))
    later = cv2.imread(str(out / "g1_p005.png"))
    assert start.shape == (180, 320, 3)
    assert np.abs(start.astype(int) - later.astype(int)).mean() > 0.5  # three pieces moved
    # Other games into the same folder: refused.
    with pytest.raises(DatasetDirError, match="games"):
        render_game_set(out, tiny_pgn, [2], width=320, height=180, images="g2_p000.png",
                        progress=False)


@pytest.mark.parametrize("games, text, needle", [
    ("3", TINY_PGN, "holds 2 games; no game number 3"),
    ("1", '[Event "x"]\n\n1. e4 e5 2. Ke3 *\n', "game 1: python-chess cannot parse it"),
    ("1", "this is not a pgn file\n", "game 1 has no moves"),
    ("1", "", "holds no game"),
    ("0", TINY_PGN, "1-based"),
    ("1,x", TINY_PGN, "--games must be game numbers"),
])
def test_bad_pgn_or_game_numbers_are_one_line_errors(games, text, needle, tmp_path, capsys):
    pgn = tmp_path / "games.pgn"
    pgn.write_text(text)
    out = tmp_path / "out"
    assert main(["datagen", "game", "--pgn", str(pgn), "--games", games, "--out", str(out),
                 "--no-progress"]) == 2
    line = _error_line(capsys)
    assert needle in line, line
    assert not out.exists()  # nothing made before the input is checked
