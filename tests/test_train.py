"""Training: models, augmentation, the loop (loss falls, a tiny set is fitted), checkpoints
(reload; their corruption is tests/perception/test_classifier.py), resume after a kill, and the
command line.

Small inputs and a ten-image data set at 480 x 270 made once per module.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch

from twin.cli import main
from twin.datagen.run import generate
from twin.datagen.settings import GenerationConfig
from twin.perception import networks
from twin.perception.classifier import Classifier, read_meta
from twin.perception.errors import CheckpointError, TrainingDataError, UnknownArchitectureError
from twin.perception.network_input import prepare_crops
from twin.perception.tasks import OCCUPANCY, PIECE, get_task
from twin.train import models
from twin.train.data import ArrayChunks, CropArrays, SyntheticChunks, load_split
from twin.train.errors import PretrainedWeightsError, TrainingDivergedError
from twin.train.evaluate import predict_logits
from twin.train.trainer import STATE_FILE, TrainConfig, Trainer, parse_epochs
from twin.train.transforms import Augmentation, augment, input_size

TINY = GenerationConfig(positions=10, seed=3, width=480, height=270, shard_size=5)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("train") / "tiny"
    generate(folder, TINY, workers=0, progress=False)
    return folder


def _toy_arrays(n_per_class: int = 4, hw=(32, 32), classes: int = 2, seed: int = 0) -> CropArrays:
    """Separable crops: class k is a flat colour with noise."""
    rng = np.random.default_rng(seed)
    xs, ys = [], []
    for k in range(classes):
        base = np.array([40 + 180 * (k % 2), 60 + 60 * (k // 2), 200 - 150 * (k % 2)], np.float64)
        for _ in range(n_per_class):
            xs.append(np.clip(base + rng.normal(0, 12, (*hw, 3)), 0, 255).astype(np.uint8))
            ys.append(k)
    n = len(ys)
    return CropArrays(np.stack(xs), np.array(ys, np.int64), np.full(n, -1), np.zeros(n, np.int64))


# -- small pure parts ---------------------------------------------------------------------
def test_parse_epochs():
    assert parse_epochs("500+500") == (500, 500)
    assert parse_epochs("7") == (0, 7)
    assert parse_epochs("0+3") == (0, 3)
    for bad in ("0+0", "a+1", "1+2+3", "-1+2", ""):
        with pytest.raises(TrainingDataError):
            parse_epochs(bad)


def test_tasks_and_sizes():
    assert OCCUPANCY.classes == ("empty", "occupied") and OCCUPANCY.crop_hw == (100, 100)
    assert PIECE.crop_hw == (200, 100) and len(PIECE.classes) == 12
    assert input_size(PIECE.crop_hw, 0.64) == (128, 64)
    assert input_size((100, 100), 0.5, min_side=75) == (75, 75)
    with pytest.raises(TrainingDataError):
        get_task("bishops")


@pytest.mark.parametrize("arch", networks.ARCHITECTURES)
def test_every_architecture_classifies_its_smallest_input(arch):
    a = networks.get_architecture(arch)
    model = models.build_model(arch, 12).eval()
    side = max(a.min_side, 64)
    with torch.inference_mode():
        out = model(torch.zeros(2, 3, side, side // 2 if side >= 150 else side))
    assert out.shape == (2, 12)
    head = models.head_parameters(model, arch)
    assert 0 < sum(p.numel() for p in head) < models.count_parameters(model)


def test_unknown_architecture():
    with pytest.raises(UnknownArchitectureError, match="resnet34"):
        networks.get_architecture("vgg11")


def test_local_pretrained_weights_load_all_but_the_head(tmp_path):
    donor = models.build_model("resnet18", 1000)
    path = tmp_path / "resnet18.pth"
    torch.save(donor.state_dict(), path)
    model = models.build_model("resnet18", 2, pretrained=str(path))
    assert torch.equal(model.conv1.weight, donor.conv1.weight)
    assert model.fc.out_features == 2
    with pytest.raises(PretrainedWeightsError, match="not found"):
        models.build_model("resnet18", 2, pretrained=str(tmp_path / "missing.pth"))
    (tmp_path / "junk.pth").write_bytes(b"not a torch file")
    with pytest.raises(PretrainedWeightsError, match="cannot read"):
        models.build_model("resnet18", 2, pretrained=str(tmp_path / "junk.pth"))


def test_imagenet_weights_offline_without_cache_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("TWIN_OFFLINE", "1")
    monkeypatch.setattr(torch.hub, "get_dir", lambda: str(tmp_path))
    with pytest.raises(PretrainedWeightsError, match="TWIN_OFFLINE"):
        models.build_model("resnet18", 2, pretrained="imagenet")


def test_augmentation_is_seeded_and_changes_pixels():
    batch = torch.from_numpy(_toy_arrays(3, (40, 20), 2).x)
    a = augment(batch, torch.Generator().manual_seed(1))
    b = augment(batch, torch.Generator().manual_seed(1))
    c = augment(batch, torch.Generator().manual_seed(2))
    assert a.shape == batch.shape and a.dtype == torch.uint8
    assert torch.equal(a, b) and not torch.equal(a, c)
    assert (a.float() - batch.float()).abs().mean() > 2
    none = Augmentation(0.0, 0.0, 0.0, 0.0, (1.0, 1.0), (0.0, 0.0))
    same = augment(batch, torch.Generator().manual_seed(1), none)
    assert (same.float() - batch.float()).abs().max() <= 2


def test_prepare_crops_resizes_and_checks_shape():
    crops = np.zeros((3, 200, 100, 3), np.uint8)
    assert prepare_crops(crops, (128, 64)).shape == (3, 128, 64, 3)
    with pytest.raises(ValueError):
        prepare_crops(np.zeros((3, 200, 100), np.uint8), (128, 64))


# -- the loop -----------------------------------------------------------------------------
def test_training_lowers_the_loss_and_fits_a_tiny_set(tmp_path):
    data = _toy_arrays(4, (32, 32), 4)
    cfg = TrainConfig(task="piece", arch="resnet18", epochs_head=2, epochs_all=12, lr_head=1e-3,
                      lr_all=1e-3, batch_size=8, augment=False, input_hw_fixed=[32, 32])
    summary = Trainer(cfg, tmp_path / "run", ArrayChunks(data), data, progress=False).run()
    hist = summary["history"]
    assert [h["phase"] for h in hist[:3]] == ["head", "head", "all"]
    assert hist[-1]["train_loss"] < 0.5 * hist[0]["train_loss"]
    assert summary["val"]["accuracy"] == 1.0
    assert (tmp_path / "run" / "confusion_val.png").stat().st_size > 1000
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert len(metrics["history"]) == 14 and metrics["best"]["val_accuracy"] == 1.0


def test_a_diverging_run_stops_with_a_clear_error_and_keeps_its_state(tmp_path):
    data = _toy_arrays(3, (32, 32), 2)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_all=3, batch_size=6,
                      augment=False, input_hw_fixed=[32, 32])
    trainer = Trainer(cfg, tmp_path / "nan", ArrayChunks(data), data, progress=False)
    with torch.no_grad():
        trainer.model.fc.bias.fill_(float("nan"))
    with pytest.raises(TrainingDivergedError, match="lower learning rate"):
        trainer.run()
    assert not (tmp_path / "nan" / STATE_FILE).exists()  # nothing half-trained was saved


def test_head_phase_leaves_the_backbone_unchanged(tmp_path):
    data = _toy_arrays(3, (32, 32), 2)
    torch.manual_seed(0)
    cfg = TrainConfig(task="occupancy", arch="resnet18", epochs_head=2, epochs_all=0,
                      batch_size=6, augment=False, input_hw_fixed=[32, 32])
    trainer = Trainer(cfg, tmp_path / "run", ArrayChunks(data), data, progress=False)
    conv_before = trainer.model.layer1[0].conv1.weight.detach().clone()
    fc_before = trainer.model.fc.weight.detach().clone()
    trainer.run()
    assert torch.equal(trainer.model.layer1[0].conv1.weight, conv_before)
    assert not torch.equal(trainer.model.fc.weight, fc_before)


def test_checkpoint_reloads_and_predicts_the_same(tmp_path):
    data = _toy_arrays(3, (100, 100), 2)
    cfg = TrainConfig(task="occupancy", arch="mobilenet_v3_small", epochs_all=1, batch_size=6,
                      input_hw_fixed=[64, 64])
    trainer = Trainer(cfg, tmp_path / "run", ArrayChunks(CropArrays(
        prepare_crops(data.x, (64, 64)), data.y, data.sample, data.square)), None, progress=False)
    trainer.run()
    clf = Classifier(tmp_path / "run" / "last", device="cpu")
    assert clf.task == "occupancy" and clf.input_hw == (64, 64)
    expected = torch.softmax(predict_logits(trainer.model, CropArrays(
        prepare_crops(data.x, (64, 64)), data.y, data.sample, data.square)), 1).numpy()
    np.testing.assert_allclose(clf.predict_proba(data.x), expected, atol=1e-5)
    meta = read_meta(tmp_path / "run" / "last")
    assert meta["arch"] == "mobilenet_v3_small" and meta["crop_geometry"]["square_px"] == 50
    assert meta["normalization"]["mean"][0] == pytest.approx(0.485)


def test_resume_after_a_kill_ends_where_an_uninterrupted_run_ends(tiny, tmp_path):
    task = get_task("occupancy")
    hw = (32, 32)
    cfg = TrainConfig(task="occupancy", arch="resnet18", epochs_all=2, lr_all=1e-3,
                      batch_size=16, chunk_images=3, input_hw_fixed=list(hw))
    val = load_split(tiny, "val", task, hw)

    def chunks():
        return SyntheticChunks(tiny, "train", task, hw, cfg.chunk_images, cfg.seed)

    assert len(chunks()) >= 2
    whole = Trainer(cfg, tmp_path / "whole", chunks(), val, progress=False)
    whole.run()

    class Killed(Exception):
        pass

    def kill(epoch, chunk):
        if (epoch, chunk) == (0, 1):
            raise Killed

    with pytest.raises(Killed):
        Trainer(cfg, tmp_path / "cut", chunks(), val, progress=False, after_chunk=kill).run()
    state = torch.load(tmp_path / "cut" / STATE_FILE, weights_only=True)
    assert json.loads(state["state_json"])["chunk"] == 2
    with pytest.raises(CheckpointError, match="--resume"):
        Trainer(cfg, tmp_path / "cut", chunks(), val, progress=False)
    resumed = Trainer(cfg, tmp_path / "cut", chunks(), val, resume=True, progress=False)
    resumed.run()
    for (k, a), b in zip(whole.model.state_dict().items(), resumed.model.state_dict().values()):
        if a.is_floating_point():
            torch.testing.assert_close(a, b, atol=1e-4, rtol=1e-4, msg=k)
    hist_a = json.loads((tmp_path / "whole" / "metrics.json").read_text())["history"]
    hist_b = json.loads((tmp_path / "cut" / "metrics.json").read_text())["history"]
    assert [h["train_crops"] for h in hist_a] == [h["train_crops"] for h in hist_b]


def test_resume_after_a_kill_at_the_end_of_the_head_phase(tmp_path):
    data = _toy_arrays(3, (32, 32), 2)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_head=1, epochs_all=1,
                      batch_size=6, input_hw_fixed=[32, 32])

    class Killed(Exception):
        pass

    def kill(epoch, chunk):
        raise Killed

    with pytest.raises(Killed):
        Trainer(cfg, tmp_path / "run", ArrayChunks(data), data, progress=False,
                after_chunk=kill).run()
    summary = Trainer(cfg, tmp_path / "run", ArrayChunks(data), data, resume=True,
                      progress=False).run()
    assert [h["phase"] for h in summary["history"]] == ["head", "all"]


def test_streamed_crops_match_the_stored_labels(tiny):
    task = get_task("piece")
    chunks = SyntheticChunks(tiny, "train", task, (64, 32), 4, seed=1)
    seen = np.concatenate([chunks.chunk_indices(0, k) for k in range(len(chunks))])
    assert sorted(seen.tolist()) == sorted(chunks.indices.tolist())
    arrays = chunks.load(0, 0)
    from twin.datagen.reader import SyntheticDataset
    with SyntheticDataset(tiny) as ds:
        for i in np.unique(arrays.sample):
            symbols = ds.sample(int(i)).piece_symbols()
            mine = arrays.square[arrays.sample == i]
            assert sorted(mine.tolist()) == sorted(symbols)
            for sq, y in zip(mine, arrays.y[arrays.sample == i]):
                assert task.classes[y] == symbols[int(sq)]
    chunks.close()


def test_train_command_end_to_end_and_its_errors(tiny, tmp_path, capsys):
    out = tmp_path / "occ"
    args = ["train", "--data", str(tiny), "--task", "occupancy", "--arch", "resnet18",
            "--input-scale", "0.32", "--epochs", "0+1", "--out", str(out), "--no-progress",
            "--json", "--chunk-images", "4"]
    assert main(args) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["best"]["epoch"] == 1 and (out / "best" / "model.json").is_file()
    assert main(args) == 2
    assert "--resume" in capsys.readouterr().err
    assert main(args + ["--resume"]) == 0  # already finished: nothing more to do
    assert main(["train", "--data", str(tmp_path / "none"), "--task", "piece", "--arch",
                 "resnet18", "--epochs", "1", "--out", str(tmp_path / "x")]) == 2
    assert "error" in capsys.readouterr().err


def test_cosine_schedule_per_phase():
    cfg = TrainConfig(task="piece", arch="small_cnn", epochs_head=2, epochs_all=4, lr_head=1e-3,
                      lr_all=1e-4, cosine=True)
    assert cfg.lr(0) == pytest.approx(1e-3) and cfg.lr(1) < 1e-3
    assert cfg.lr(2) == pytest.approx(1e-4)
    lrs = [cfg.lr(e) for e in range(2, 6)]
    assert all(a > b for a, b in zip(lrs, lrs[1:])) and lrs[-1] > 1e-6
    flat = TrainConfig(task="piece", arch="small_cnn", epochs_head=2, epochs_all=4)
    assert [flat.lr(e) for e in range(6)] == [1e-3] * 2 + [1e-4] * 4


def test_cached_chunks_cut_each_image_once(tiny, monkeypatch):
    from twin.train import data

    calls = []
    real = data.sample_crops
    monkeypatch.setattr(data, "sample_crops", lambda *a, **k: calls.append(1) or real(*a, **k))
    chunks = SyntheticChunks(tiny, "train", get_task("occupancy"), (32, 32), 4, cache=True)
    first = CropArrays.concat([chunks.load(0, k) for k in range(len(chunks))], (32, 32))
    n = len(calls)
    again = CropArrays.concat([chunks.load(1, k) for k in range(len(chunks))], (32, 32))
    assert n == chunks.images and len(calls) == n
    order_a, order_b = np.lexsort((first.square, first.sample)), np.lexsort((again.square, again.sample))
    assert np.array_equal(first.x[order_a], again.x[order_b])
    chunks.close()


@pytest.mark.parametrize("first, build", [
    ("", "from twin.train.models import build_model"),
    ("import twin.train\n", "from twin.train.models import build_model"),
    ("", "from twin.perception.networks import build_network as build_model"),
], ids=["render-first", "twin.train-imported-before-the-render", "perception-networks"])
def test_training_imports_after_software_rendering(first, build):
    # Mesa's llvmpipe (MUJOCO_GL=egl on a CPU) and triton each carry an LLVM; importing torchvision
    # after a render used to crash the process. A fresh process renders, then trains a step.
    import os
    import subprocess
    import sys

    script = first + (
        "import mujoco\n"
        "m = mujoco.MjModel.from_xml_string(\"<mujoco><worldbody><geom size='1'/></worldbody></mujoco>\")\n"
        "r = mujoco.Renderer(m, 32, 32); d = mujoco.MjData(m); r.update_scene(d); r.render()\n"
        "import torch\n"
        f"{build}\n"
        "model = build_model('small_cnn', 2)\n"
        "model(torch.randn(2, 3, 48, 48)).sum().backward()\n"
        "print('trained after rendering')\n")
    env = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "trained after rendering" in done.stdout


def test_amp_on_a_cpu_without_bf16_warns_when_the_run_starts(tmp_path, monkeypatch):
    from twin.train import trainer as trainer_module

    data = _toy_arrays(3, (32, 32), 2)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_all=1, batch_size=6,
                      augment=False, input_hw_fixed=[32, 32], amp=True, device="cpu")
    monkeypatch.setattr(trainer_module, "amp_advice", lambda device: f"no bf16 on {device}")
    with pytest.warns(RuntimeWarning, match="no bf16 on cpu"):
        Trainer(cfg, tmp_path / "amp", ArrayChunks(data), data, progress=False)
    monkeypatch.setattr(trainer_module, "amp_advice", lambda device: None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Trainer(cfg, tmp_path / "amp2", ArrayChunks(data), data, progress=False)
