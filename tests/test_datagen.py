"""Synthetic data sets end to end: labels against the scene, crops, storage, workers, resume,
bad input, and the inspect / preview / export tools.

Small images and a handful of samples; the data set of the label tests is made once per module.
"""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import chess
import cv2
import h5py
import numpy as np
import pytest

from twin import board_geometry
from twin.cli import main
from twin.datagen import shards
from twin.datagen.errors import DiskFullError
from twin.datagen.reader import SyntheticDataset
from twin.datagen.run import generate
from twin.datagen.settings import GenerationConfig
from twin.files import is_disk_full
from twin.perception import crops
from twin.perception.markers import detect_markers
from twin.perception.projection import project_points

pytestmark = pytest.mark.slow

#: Markers are detectable at 960 x 540; 3 shards of 2 images.
LABELLED = GenerationConfig(positions=6, seed=11, width=960, height=540, shard_size=2)
#: The smallest useful data set, for worker and storage checks (with depth maps).
SMALL = GenerationConfig(positions=4, seed=5, width=320, height=180, shard_size=2, depth=True)


def _rows(folder: Path) -> list[dict]:
    with SyntheticDataset(folder) as ds:
        return [dict(s.row) for s in ds]


def _assert_same(a: list[dict], b: list[dict]) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for key in x:
            u, v = np.asarray(x[key]), np.asarray(y[key])
            assert u.dtype == v.dtype, key
            assert np.array_equal(u, v, equal_nan=u.dtype.kind == "f"), (x["index"], key)


@pytest.fixture(scope="module")
def labelled(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("datagen") / "labelled"
    report = generate(folder, LABELLED, workers=0, progress=False)
    assert report.made == 6 and report.shards == 3
    return folder


def test_markers_lie_where_the_labels_say(labelled):
    errors, seen = [], 0
    with SyntheticDataset(labelled) as ds:
        for sample in ds:
            image = sample.image()
            assert image.shape == (540, 960, 3)
            pose = sample.pose()
            found = detect_markers(image)
            seen += len(found)
            for mid, corners in found.items():
                truth = project_points(
                    board_geometry.board_to_world(board_geometry.marker_corners_board(mid), pose),
                    sample.K, sample.T_world_cam)
                errors.append(np.linalg.norm(corners - truth, axis=1))
            geometry = sample.geometry()
            assert np.allclose(geometry.corners_px, sample.corners_px, atol=1e-3)
            assert np.allclose(geometry.grid_px, sample.grid_px, atol=1e-3)
    errors = np.concatenate(errors)
    assert seen >= 3 * len(ds)  # markers hidden by the gripper now and then, not all
    assert np.median(errors) < 0.6 and errors.max() < 2.0, errors


def test_masks_and_visibility_agree_with_the_pieces(labelled):
    with SyntheticDataset(labelled) as ds:
        for sample in ds:
            labels = sample.label_map()
            occupied = set(np.flatnonzero(sample.occupancy()))
            present = set(np.unique(labels).tolist()) - {0, 255}
            assert present <= {sq + 1 for sq in occupied}
            vis = np.asarray(sample.visibility)
            assert np.all(np.isnan(vis[list(set(range(64)) - occupied)]))
            assert np.all((vis[list(occupied)] >= 0) & (vis[list(occupied)] <= 1))
            for sq in occupied:
                if vis[sq] < 0.3:
                    continue
                x, y, w, h = sample.bbox[sq]
                assert sample.visible_px[sq] == np.count_nonzero(labels == sq + 1)
                # the piece's base centre projects into (or just below) its mask's box
                base = board_geometry.board_to_world(
                    board_geometry.square_centre_board(sq) + sample.offsets[sq], sample.pose())
                u, v = project_points(base, sample.K, sample.T_world_cam)
                assert x - 2 <= u <= x + w + 2 and y <= v <= y + h + 6, chess.square_name(sq)
            assert np.nanmean(vis) > 0.8
            assert sample.joint_qpos.shape == (9,) and sample.K.shape == (3, 3)
            assert set(sample.params()) >= {"lights", "materials", "camera", "sensor"}


def test_crops_of_empty_and_occupied_squares_differ(labelled):
    with SyntheticDataset(labelled) as ds:
        sample = max(ds, key=lambda s: int(np.sum(s.occupancy())))
    occ = sample.occupancy_crops()
    assert occ.shape == (64, 100, 100, 3)
    label_top = crops.occupancy_top_view(sample.label_map(), sample.geometry())
    spread = occ[:, 30:70, 30:70].reshape(64, -1, 3).std(axis=1).mean(axis=1)
    full = [sq for sq in range(64) if sample.occupancy()[sq] and sample.visibility[sq] > 0.8]
    empty = [sq for sq in range(64) if not sample.occupancy()[sq]]
    assert full and empty
    for sq in full:  # the crop centres on its own piece
        assert np.any(crops.occupancy_crop(label_top, sq)[30:70, 30:70] == sq + 1)
    for sq in empty:
        assert not np.any(crops.occupancy_crop(label_top, sq)[40:60, 40:60] == sq + 1)
    assert np.median(spread[full]) > 2 * np.median(spread[empty])
    pieces = sample.piece_crops()
    assert pieces.shape == (len(np.flatnonzero(sample.occupancy())), 200, 100, 3)


def test_reader_streams(labelled):
    with SyntheticDataset(labelled, max_open=1) as ds:
        assert len(ds) == 6 and not ds._open  # nothing opened up front
        seen = []
        for sample in ds:
            assert len(ds._open) <= 1
            seen.append(int(sample.index))
        assert seen == list(range(6))
        assert ds[-1].index == 5
        with pytest.raises(IndexError):
            ds[6]
    with SyntheticDataset(labelled, split="train", fields=["fen", "pieces"]) as train:
        assert len(train) == ds.manifest.split_counts()["train"]
        row = train[0].row
        assert set(row) == {"fen", "pieces"}
    with h5py.File(labelled / shards.shard_name(0)) as f:
        assert f.attrs["format"] == "chess-twin-datagen" and f.attrs["format_version"] == 1
        assert json.loads(f.attrs["config"])["seed"] == LABELLED.seed
        data = f[shards.GROUP]
        assert data["image"].chunks == (1,) and data["grid_px"].chunks == (1, 9, 9, 2)
        assert data["grid_px"].compression == "gzip"
        assert data["image"].attrs["encoding"] == "jpeg"


def test_inspect_preview_export(labelled, tmp_path, capsys):
    assert main(["datagen", "inspect", str(labelled), "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["stored"] == 6 and stats["complete"] and stats["shards"] == [3, 3]
    assert sum(stats["classes"]["all"].values()) == 6 * 64
    assert main(["datagen", "inspect", str(labelled)]) == 0
    assert "squares per class" in capsys.readouterr().out
    out = tmp_path / "preview.png"
    assert main(["datagen", "preview", str(labelled), "--index", "2", "--out", str(out)]) == 0
    drawn = cv2.imread(str(out))
    assert drawn.shape == (540, 960, 3)
    export = tmp_path / "chesscog"
    assert main(["datagen", "export", str(labelled), "--out", str(export),
                 "--format", "chesscog"]) == 0
    jsons = sorted(export.rglob("*.json"))
    assert len(jsons) == 6 and len(list(export.rglob("*.png"))) == 6
    label = json.loads(jsons[0].read_text())
    assert {"fen", "white_turn", "corners", "pieces"} <= set(label)
    with SyntheticDataset(labelled) as ds:
        sample = ds.sample(label["twin"]["index"])
        assert label["fen"] == sample.board.board_fen()
        assert len(label["pieces"]) == int(np.sum(sample.occupancy()))
        image = cv2.imread(str(jsons[0].with_suffix(".png")))
        assert np.array_equal(image, sample.image(bgr=True))


def test_same_data_whatever_the_number_of_workers(tmp_path):
    one = generate(tmp_path / "one", SMALL, workers=1, progress=False)
    two = generate(tmp_path / "two", SMALL, workers=2, progress=False)
    assert one.made == two.made == 4
    _assert_same(_rows(tmp_path / "one"), _rows(tmp_path / "two"))
    with SyntheticDataset(tmp_path / "one") as ds:
        sample = ds[0]
        depth = sample.depth()
        assert depth.shape == (180, 320)
        u, v = np.round(sample.grid_px[4, 4]).astype(int)  # the board centre, 0.5-0.7 m away
        camera_z = (sample.T_world_cam[:3, :3].T @ (np.append(sample.board_pose[:2],
                    sample.board_pose[3]) - sample.T_world_cam[:3, 3]))[2]
        assert abs(depth[v, u] - camera_z) < 0.08  # a piece may stand there


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "twin.cli", "datagen", *args]


def test_resume_after_a_kill(labelled, tmp_path):
    folder = tmp_path / "killed"
    args = ["--positions", "6", "--seed", "11", "--width", "960", "--height", "540",
            "--shard-size", "2", "--workers", "1", "--out", str(folder), "--no-progress"]
    proc = subprocess.Popen(_cli(*args), start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    first = folder / shards.shard_name(0)
    deadline = time.monotonic() + 180
    while not first.exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)  # the run and its worker, mid-way
    proc.wait()
    written = sorted(p.name for p in folder.glob("shard_*.h5"))
    assert first.name in written and len(written) < 3, written
    done = subprocess.run(_cli("--resume", "--out", str(folder), "--no-progress"),
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert not [p for p in folder.iterdir() if shards.is_temp(p.name)]
    rows = _rows(folder)
    assert [int(r["index"]) for r in rows] == list(range(6))  # no gap, no duplicate
    _assert_same(rows, _rows(labelled))  # and the same as a run never killed
    assert json.loads((folder / "manifest.json").read_text())["complete"]


def test_bad_input_is_reported_and_loses_nothing(labelled, tmp_path, capsys):
    def run(*args) -> str:
        assert main(["datagen", *args]) == 2
        err = capsys.readouterr().err
        assert err.startswith("twin: error: ") and err.count("\n") == 1, err
        return err

    out = str(tmp_path / "new")
    assert "not found" in run("--pgn", str(tmp_path / "missing.pgn"), "--positions", "2", "--out", out)
    garbage = tmp_path / "garbage.pgn"
    garbage.write_text("not a game\n")
    assert "no game" in run("--pgn", str(garbage), "--positions", "2", "--out", out)
    short = tmp_path / "short.pgn"
    short.write_text('[Event "x"]\n\n1. e4 e5 2. Nf3 *\n')
    assert "only 4" in run("--pgn", str(short), "--positions", "10", "--out", out)
    assert not Path(out).exists()
    assert "must be positive" in run("--positions", "0", "--out", out)
    assert "must be positive" in run("--width", "0", "--out", out)
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    assert "not empty" in run("--positions", "2", "--out", str(other))
    assert (other / "notes.txt").read_text() == "keep me"
    before = {p.name: p.stat().st_mtime_ns for p in labelled.iterdir()}
    assert "already holds a complete data set" in run("--positions", "6", "--out", str(labelled))
    assert "other settings" in run("--resume", "--seed", "12", "--out", str(labelled))
    assert {p.name: p.stat().st_mtime_ns for p in labelled.iterdir()} == before
    assert "no manifest" in run("inspect", str(other))


def test_disk_full_keeps_the_complete_shards(tmp_path, monkeypatch):
    real = shards._write_h5

    def fill_up(path, samples, attrs, image_format):
        if attrs["shard"] == 1:
            real(path, samples, attrs, image_format)  # a partial temp file, then no space,
            raise OSError("Can't write data (file write failed: time = x, filename = 'y', "
                          "errno = 28, error message = 'No space left on device')")  # as h5py
        real(path, samples, attrs, image_format)

    monkeypatch.setattr(shards, "_write_h5", fill_up)
    with pytest.raises(DiskFullError, match="full.*--resume"):
        generate(tmp_path / "full", SMALL, workers=0, progress=False)
    names = sorted(p.name for p in (tmp_path / "full").iterdir())
    assert names == ["manifest.json", shards.shard_name(0)]
    assert is_disk_full(OSError(errno.ENOSPC, "No space left on device"))
    monkeypatch.setattr(shards, "_write_h5", real)
    report = generate(tmp_path / "full", None, workers=0, resume=True, progress=False)
    assert report.made == 2 and report.total == 4
    assert [int(r["index"]) for r in _rows(tmp_path / "full")] == [0, 1, 2, 3]
