"""The training loop (twin.train.trainer): the loss falls and a tiny set is fitted, the phases,
divergence, resume after a kill, the cosine schedule, the bf16 warning, and an output folder
checked before any data is read."""

from __future__ import annotations

import json
import warnings

import pytest
import torch

from twin.errors import OutputError
from twin.perception.errors import CheckpointError
from twin.perception.tasks import get_task
from twin.train.data import ArrayChunks, SyntheticChunks, load_split
from twin.train.errors import TrainingDivergedError
from twin.train.trainer import STATE_FILE, TrainConfig, Trainer, train_on_dataset


def test_training_lowers_the_loss_and_fits_a_tiny_set(tmp_path, toy_arrays):
    data = toy_arrays(4, (32, 32), 4)
    cfg = TrainConfig(task="piece", arch="small_cnn", epochs_head=2, epochs_all=12, lr_head=1e-3,
                      lr_all=1e-3, batch_size=8, augment=False, input_hw_fixed=[32, 32])
    summary = Trainer(cfg, tmp_path / "run", ArrayChunks(data), data, progress=False).run()
    hist = summary["history"]
    assert [h["phase"] for h in hist[:3]] == ["head", "head", "all"]
    assert hist[-1]["train_loss"] < 0.5 * hist[0]["train_loss"]
    assert summary["val"]["accuracy"] == 1.0
    assert (tmp_path / "run" / "confusion_val.png").stat().st_size > 1000
    metrics = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert len(metrics["history"]) == 14 and metrics["best"]["val_accuracy"] == 1.0


def test_a_diverging_run_stops_with_a_clear_error_and_keeps_its_state(tmp_path, toy_arrays):
    data = toy_arrays(3, (32, 32), 2)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_all=3, batch_size=6,
                      augment=False, input_hw_fixed=[32, 32])
    trainer = Trainer(cfg, tmp_path / "nan", ArrayChunks(data), data, progress=False)
    with torch.no_grad():
        trainer.model.fc.bias.fill_(float("nan"))
    with pytest.raises(TrainingDivergedError, match="lower learning rate"):
        trainer.run()
    assert not (tmp_path / "nan" / STATE_FILE).exists()  # nothing half-trained was saved


def test_head_phase_leaves_the_backbone_unchanged(tmp_path, toy_arrays):
    data = toy_arrays(3, (32, 32), 2)
    torch.manual_seed(0)
    cfg = TrainConfig(task="occupancy", arch="resnet18", epochs_head=2, epochs_all=0,
                      batch_size=6, augment=False, input_hw_fixed=[32, 32])
    trainer = Trainer(cfg, tmp_path / "run", ArrayChunks(data), data, progress=False)
    conv_before = trainer.model.layer1[0].conv1.weight.detach().clone()
    fc_before = trainer.model.fc.weight.detach().clone()
    trainer.run()
    assert torch.equal(trainer.model.layer1[0].conv1.weight, conv_before)
    assert not torch.equal(trainer.model.fc.weight, fc_before)


def test_resume_after_a_kill_ends_where_an_uninterrupted_run_ends(tiny, tmp_path):
    task = get_task("occupancy")
    hw = (32, 32)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_all=2, lr_all=1e-3,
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


def test_resume_after_a_kill_at_the_end_of_the_head_phase(tmp_path, toy_arrays):
    data = toy_arrays(3, (32, 32), 2)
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


def test_resume_with_other_settings_is_refused(tmp_path, toy_arrays):
    data = toy_arrays(3, (32, 32), 2)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_all=1, batch_size=6,
                      augment=False, input_hw_fixed=[32, 32])
    Trainer(cfg, tmp_path / "run", ArrayChunks(data), data, progress=False).run()
    other = TrainConfig(**{**cfg.to_dict(), "seed": 1})
    with pytest.raises(CheckpointError, match="made with other settings"):
        Trainer(other, tmp_path / "run", ArrayChunks(data), data, resume=True, progress=False)


def test_cosine_schedule_per_phase():
    cfg = TrainConfig(task="piece", arch="small_cnn", epochs_head=2, epochs_all=4, lr_head=1e-3,
                      lr_all=1e-4, cosine=True)
    assert cfg.lr(0) == pytest.approx(1e-3) and cfg.lr(1) < 1e-3
    assert cfg.lr(2) == pytest.approx(1e-4)
    lrs = [cfg.lr(e) for e in range(2, 6)]
    assert all(a > b for a, b in zip(lrs, lrs[1:])) and lrs[-1] > 1e-6
    flat = TrainConfig(task="piece", arch="small_cnn", epochs_head=2, epochs_all=4)
    assert [flat.lr(e) for e in range(6)] == [1e-3] * 2 + [1e-4] * 4


def test_config_checks_and_round_trip():
    cfg = TrainConfig(task="piece", arch="small_cnn", epochs_head=1, epochs_all=2,
                      notes={"data": "/d"})
    assert cfg.epochs == 3 and cfg.phase(0) == "head" and cfg.phase(1) == "all"
    assert TrainConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    fixed = TrainConfig(task="piece", arch="small_cnn", input_hw_fixed=[10, 20])
    assert fixed.input_hw() == (10, 20)
    from twin.perception.errors import TrainingDataError, UnknownArchitectureError

    with pytest.raises(TrainingDataError, match="at least one epoch"):
        TrainConfig(task="piece", arch="small_cnn", epochs_head=0, epochs_all=0)
    with pytest.raises(UnknownArchitectureError):
        TrainConfig(task="piece", arch="vgg11")


def test_amp_on_a_cpu_without_bf16_warns_when_the_run_starts(tmp_path, monkeypatch, toy_arrays):
    from twin.train import trainer as trainer_module

    data = toy_arrays(3, (32, 32), 2)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_all=1, batch_size=6,
                      augment=False, input_hw_fixed=[32, 32], amp=True, device="cpu")
    monkeypatch.setattr(trainer_module, "amp_advice", lambda device: f"no bf16 on {device}")
    with pytest.warns(RuntimeWarning, match="no bf16 on cpu"):
        Trainer(cfg, tmp_path / "amp", ArrayChunks(data), data, progress=False)
    monkeypatch.setattr(trainer_module, "amp_advice", lambda device: None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Trainer(cfg, tmp_path / "amp2", ArrayChunks(data), data, progress=False)


def test_an_unwritable_output_folder_is_refused_before_the_data_is_read(tmp_path, monkeypatch,
                                                                        toy_arrays):
    from twin.train import trainer as trainer_module

    (tmp_path / "file").write_text("x")
    opened = []
    monkeypatch.setattr(trainer_module, "SyntheticChunks", lambda *a, **k: opened.append(a))
    cfg = TrainConfig(task="occupancy", arch="small_cnn", notes={"data": str(tmp_path / "none")})
    with pytest.raises(OutputError, match="file is not a writable folder"):
        train_on_dataset(cfg, tmp_path / "file" / "run", progress=False)
    assert opened == []
    data = toy_arrays(1, (32, 32), 2)
    with pytest.raises(OutputError, match="not a folder"):
        Trainer(cfg, tmp_path / "file", ArrayChunks(data), data, progress=False)
    assert (tmp_path / "file").read_text() == "x"
