"""A stored sample read back for recognition (twin.perception.dataset_sample), from a data set
written by twin.datagen's own shard writer and from its chesscog export; it must agree with
twin.datagen.reader, the generator's reader (no rendering: the samples are made up)."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
import pytest

from twin import config
from twin.core.transforms import look_at_opencv
from twin.files import sha256_file
from twin.perception.dataset_sample import DATASET_FORMAT, read_dataset_sample
from twin.perception.errors import SampleError

FENS = ["rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1",
        "rnbqkbnr/pppppppp/8/8/4P3/8/PPPP1PPP/RNBQKBNR b KQkq - 0 1",
        "8/8/8/4k3/8/8/4K3/8 w - - 0 1"]


def _sample(index: int) -> SimpleNamespace:
    rng = np.random.default_rng(index)
    image = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    K = config.CameraIntrinsics(64, 48).matrix()
    return SimpleNamespace(
        index=index, seed=100 + index, fen=FENS[index], split="train", view="ready",
        image=cv2.imencode(".png", image)[1].tobytes(),
        labels=cv2.imencode(".png", np.zeros((48, 64), np.uint8))[1].tobytes(), depth=None,
        corners_px=rng.uniform(0, 48, (4, 2)), grid_px=rng.uniform(0, 48, (9, 9, 2)), K=K,
        T_world_cam=look_at_opencv([0.01 * index, 0.1, 0.5], [0.0, 0.4, 0.0]),
        board_pose=np.array([0.001 * index, 0.4, 0.01, 0.015]), joint_qpos=np.zeros(9),
        pieces=np.full(64, -1, np.int8), visible_px=np.zeros(64, np.int32),
        hidden_px=np.zeros(64, np.int32), visibility=np.full(64, np.nan, np.float32),
        bbox=np.zeros((64, 4), np.int32), offsets=np.zeros((64, 2), np.float32),
        yaws=np.zeros(64, np.float32), params=json.dumps({"index": index}))


@pytest.fixture(scope="module")
def dataset(tmp_path_factory) -> Path:
    """Three samples in shards of two, written by the generator's writer, with shard records."""
    from twin.datagen.manifest import Manifest
    from twin.datagen.positions import Position
    from twin.datagen.settings import GenerationConfig
    from twin.datagen.shards import write_shard

    folder = tmp_path_factory.mktemp("ds") / "ds"
    folder.mkdir()
    cfg = GenerationConfig(positions=3, width=64, height=48, shard_size=2, image_format="png")
    manifest = Manifest(cfg, [Position(fen, "train") for fen in FENS], complete=True)
    manifest.write(folder)
    for shard, (start, stop) in enumerate(cfg.shard_ranges()):
        write_shard(folder, shard, start, stop, [_sample(i) for i in range(start, stop)],
                    json.dumps(cfg.to_dict()), "png")
    values = json.loads((folder / "manifest.json").read_text())
    for entry in values["shards"]:  # what the generator records once a shard is written
        path = folder / entry["file"]
        entry.update(samples=entry["stop"] - entry["start"], bytes=path.stat().st_size,
                     sha256=sha256_file(path))
    (folder / "manifest.json").write_text(json.dumps(values))
    return folder


def _copy(folder: Path, tmp_path: Path) -> Path:
    import shutil

    return Path(shutil.copytree(folder, tmp_path / "copy"))


def test_the_format_is_the_generators():
    from twin.datagen.settings import FORMAT
    from twin.datagen.shards import GROUP

    from twin.perception.dataset_sample import SHARD_GROUP

    assert DATASET_FORMAT == FORMAT and SHARD_GROUP == GROUP


@pytest.mark.parametrize("index", [0, 1, 2])
def test_a_sample_is_what_the_generators_reader_reads(dataset, index):
    from twin.datagen.reader import SyntheticDataset

    mine = read_dataset_sample(dataset, index)
    with SyntheticDataset(dataset) as ds:
        theirs = ds.sample(index)
        assert np.array_equal(mine.image, theirs.image())
        np.testing.assert_array_equal(mine.camera["K"], theirs.K)
        np.testing.assert_array_equal(mine.camera["T_world_cam"], theirs.T_world_cam)
        np.testing.assert_array_equal(mine.camera["board_pose"], theirs.board_pose)
        assert mine.fen == theirs.fen == FENS[index]
    assert mine.where == f"{dataset}[{index}] (shard_0000{index // 2}.h5)"


def test_an_index_out_of_range_or_a_missing_shard_is_named(dataset, tmp_path):
    with pytest.raises(SampleError, match=r"--index 3 is out of range: .* holds 3 samples \(0..2\)"):
        read_dataset_sample(dataset, 3)
    copy = _copy(dataset, tmp_path)
    (copy / "shard_00001.h5").unlink()
    assert read_dataset_sample(copy, 1).fen == FENS[1]
    with pytest.raises(SampleError, match=r"\[2\] \(shard_00001.h5\): the shard is missing"):
        read_dataset_sample(copy, 2)


def test_a_shard_whose_bytes_changed_is_refused(dataset, tmp_path):
    copy = _copy(dataset, tmp_path)
    path = copy / "shard_00000.h5"
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(SampleError, match="damaged shard .*shard_00000.h5: its SHA-256 differs"):
        read_dataset_sample(copy, 0)
    path.write_bytes(bytes(data[:-10]))
    with pytest.raises(SampleError, match="damaged shard .* bytes, the manifest says"):
        read_dataset_sample(copy, 0)


def test_folders_that_hold_no_data_set_are_named(tmp_path):
    with pytest.raises(SampleError, match="data set folder not found"):
        read_dataset_sample(tmp_path / "none", 0)
    with pytest.raises(SampleError, match="neither a twin datagen data set"):
        read_dataset_sample(tmp_path, 0)
    (tmp_path / "manifest.json").write_text('{"format": "other"}')
    with pytest.raises(SampleError, match="is not a chess-twin-datagen manifest"):
        read_dataset_sample(tmp_path, 0)


def test_a_chesscog_export_gives_the_same_sample(dataset, tmp_path):
    from twin.datagen.export import export_chesscog

    export = tmp_path / "export"
    assert export_chesscog(dataset, export) == 3
    stored = read_dataset_sample(dataset, 2)
    sample = read_dataset_sample(export, 2)
    assert np.array_equal(sample.image, stored.image) and sample.fen == FENS[2]
    np.testing.assert_allclose(sample.camera["T_world_cam"], stored.camera["T_world_cam"])
    np.testing.assert_allclose(sample.camera["board_pose"], stored.camera["board_pose"])
    assert sample.where == str(export / "train" / "2.json")
    with pytest.raises(SampleError, match=r"--index 5 is not in the export .* samples 0..2"):
        read_dataset_sample(export, 5)
    label = export / "train" / "1.json"
    values = json.loads(label.read_text())
    del values["twin"]
    label.write_text(json.dumps(values))  # chesscog's own label: corners, no camera
    with pytest.raises(SampleError, match="holds no camera .* --corners"):
        read_dataset_sample(export, 1)
