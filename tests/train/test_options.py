"""The options of twin train / finetune, checked without torch (twin.train.options): epochs,
input and output folders, and the settings of a new or a resumed run."""

from __future__ import annotations

import argparse
import json
import os

import pytest

from twin.errors import OutputError
from twin.perception.errors import TrainingDataError
from twin.train.errors import TrainOptionError
from twin.train.options import (CONFIG_FILE, STATE_FILE, TRAIN_OPTIONS, absolute_path,
                                check_input_folder, check_output_folder, parse_epochs,
                                read_saved_config, train_config_dict)


def _args(out, resume=False, **given) -> argparse.Namespace:
    """A parsed ``twin train`` command line: None for every option not given."""
    values = {key.replace("-", "_"): None for key in (o[2:] for o, _, _ in TRAIN_OPTIONS)}
    values.update(given)
    return argparse.Namespace(out=str(out), resume=resume, **values)


def test_parse_epochs():
    assert parse_epochs("500+500") == (500, 500)
    assert parse_epochs("7") == (0, 7)
    assert parse_epochs("0+3") == (0, 3)
    for bad in ("0+0", "a+1", "1+2+3", "-1+2", ""):
        with pytest.raises(TrainingDataError):
            parse_epochs(bad)


def test_the_trainer_parses_epochs_with_the_same_function():
    from twin.train import trainer

    assert trainer.parse_epochs is parse_epochs
    assert (trainer.STATE_FILE, trainer.CONFIG_FILE) == (STATE_FILE, CONFIG_FILE)


def test_output_folders_that_exist_or_can_be_made_pass(tmp_path):
    assert check_output_folder(tmp_path) == tmp_path
    assert check_output_folder(tmp_path / "a" / "b") == tmp_path / "a" / "b"
    assert not (tmp_path / "a").exists()  # checked, not made


def test_an_output_folder_under_a_file_or_on_a_file_is_refused(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="not a folder"):
        check_output_folder(tmp_path / "file")
    with pytest.raises(OutputError, match="cannot create it, .*file is not a writable folder"):
        check_output_folder(tmp_path / "file" / "run", "--out")
    assert (tmp_path / "file").read_text() == "x"


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a read-only folder")
def test_a_read_only_output_folder_is_refused(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(OutputError, match="not writable"):
            check_output_folder(ro)
        with pytest.raises(OutputError, match="not a writable folder"):
            check_output_folder(ro / "run")
    finally:
        ro.chmod(0o755)


def test_input_folders(tmp_path):
    assert check_input_folder(tmp_path, "--data") == tmp_path
    with pytest.raises(TrainingDataError, match="--data .*: no such folder"):
        check_input_folder(tmp_path / "none", "--data")
    (tmp_path / "f").write_text("")
    with pytest.raises(TrainingDataError, match="--game .*: not a folder"):
        check_input_folder(tmp_path / "f", "--game")


def test_a_new_run_stores_absolute_paths_and_the_defaults(tmp_path, monkeypatch):
    (tmp_path / "data").mkdir()
    (tmp_path / "w.pth").write_bytes(b"")
    monkeypatch.chdir(tmp_path)
    cfg = train_config_dict(_args("run", data="data", task="piece", arch="small_cnn",
                                  epochs=(1, 2), pretrained="w.pth", max_val=3))
    assert cfg["notes"] == {"data": str(tmp_path / "data"), "max_train": None, "max_val": 3}
    assert cfg["pretrained"] == str(tmp_path / "w.pth")
    assert (cfg["epochs_head"], cfg["epochs_all"]) == (1, 2)
    assert (cfg["lr_head"], cfg["lr_all"], cfg["batch_size"], cfg["chunk_images"]) == \
        (1e-3, 1e-4, 32, 64)
    assert cfg["amp"] is False and cfg["device"] == "auto" and cfg["input_scale"] is None
    # every key is one of TrainConfig's
    from twin.train.trainer import TrainConfig

    assert TrainConfig.from_dict(cfg).notes["data"] == str(tmp_path / "data")
    imagenet = train_config_dict(_args("run", data="data", task="piece", arch="small_cnn",
                                       epochs=(0, 1), pretrained="imagenet"))
    assert imagenet["pretrained"] == "imagenet"


def test_a_new_run_needs_its_options_a_data_folder_and_a_free_output_folder(tmp_path):
    with pytest.raises(TrainOptionError, match="required .*--data, --arch, --epochs"):
        train_config_dict(_args(tmp_path / "run", task="piece"))
    with pytest.raises(TrainingDataError, match="--data .*none: no such folder"):
        train_config_dict(_args(tmp_path / "run", data=str(tmp_path / "none"), task="piece",
                                arch="small_cnn", epochs=(0, 1)))
    with pytest.raises(TrainOptionError, match="--pretrained .*: no such file"):
        train_config_dict(_args(tmp_path / "run", data=str(tmp_path), task="piece",
                                arch="small_cnn", epochs=(0, 1), pretrained="missing.pth"))
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / STATE_FILE).write_bytes(b"state")
    with pytest.raises(TrainOptionError, match="already holds a training run: pass --resume"):
        train_config_dict(_args(tmp_path / "run", data=str(tmp_path), task="piece",
                                arch="small_cnn", epochs=(0, 1)))


def _saved_run(folder, data) -> dict:
    folder.mkdir()
    config = {"task": "occupancy", "arch": "small_cnn", "epochs_head": 1, "epochs_all": 2,
              "lr_head": 1e-3, "lr_all": 1e-4, "batch_size": 16, "seed": 5, "amp": False,
              "cosine": False, "device": "auto", "cache": False, "chunk_images": 4,
              "input_scale": None, "pretrained": None, "augment": True, "base": None,
              "input_hw_fixed": None, "notes": {"data": data, "max_train": None, "max_val": 2}}
    (folder / CONFIG_FILE).write_text(json.dumps(config))
    return config


def test_resume_takes_the_saved_settings_and_accepts_the_same_ones(tmp_path):
    saved = _saved_run(tmp_path / "run", str(tmp_path))
    assert train_config_dict(_args(tmp_path / "run", resume=True)) == saved
    same = _args(tmp_path / "run", resume=True, data=str(tmp_path / "." / ""), task="occupancy",
                 arch="small_cnn", epochs=(1, 2), batch_size=16, seed=5, lr_all=1e-4, max_val=2)
    assert train_config_dict(same) == saved


@pytest.mark.parametrize("option, value, shown", [
    ("epochs", (0, 3), "made with 1+2, not 0+3"),
    ("task", "piece", "made with occupancy, not piece"),
    ("arch", "resnet18", "made with small_cnn, not resnet18"),
    ("batch_size", 8, "made with 16, not 8"),
    ("lr_head", 0.01, "made with 0.001, not 0.01"),
    ("amp", True, "made with False, not True"),
    ("max_train", 7, "made with not given, not 7"),
])
def test_resume_refuses_an_option_other_than_the_saved_one(tmp_path, option, value, shown):
    _saved_run(tmp_path / "run", str(tmp_path))
    before = (tmp_path / "run" / CONFIG_FILE).read_bytes()
    flag = "--" + option.replace("_", "-")
    with pytest.raises(TrainOptionError) as err:
        train_config_dict(_args(tmp_path / "run", resume=True, **{option: value}))
    assert str(err.value).startswith(flag + ": the run in ") and shown in str(err.value)
    assert "\n" not in str(err.value)
    assert (tmp_path / "run" / CONFIG_FILE).read_bytes() == before


def test_resume_compares_the_data_folder_as_an_absolute_path(tmp_path, monkeypatch):
    (tmp_path / "other").mkdir()
    _saved_run(tmp_path / "run", str(tmp_path))
    monkeypatch.chdir(tmp_path / "other")
    assert train_config_dict(_args(tmp_path / "run", resume=True, data=".."))["notes"]["data"] \
        == str(tmp_path)
    with pytest.raises(TrainOptionError, match=f"--data: .*made with {tmp_path}, not other"):
        train_config_dict(_args(tmp_path / "run", resume=True, data="other"))


def test_an_old_run_with_a_relative_data_folder_is_read_from_the_working_folder(tmp_path,
                                                                               monkeypatch):
    (tmp_path / "sets" / "tiny").mkdir(parents=True)
    saved = _saved_run(tmp_path / "run", "tiny")
    monkeypatch.chdir(tmp_path / "sets")
    assert train_config_dict(_args(tmp_path / "run", resume=True)) == saved  # kept relative
    assert train_config_dict(_args(tmp_path / "run", resume=True,
                                   data=str(tmp_path / "sets" / "tiny"))) == saved
    monkeypatch.chdir(tmp_path)
    with pytest.raises(TrainingDataError, match="the run's data set folder tiny: no such folder"):
        train_config_dict(_args(tmp_path / "run", resume=True))


def test_resume_needs_a_saved_run(tmp_path):
    with pytest.raises(TrainOptionError, match="holds no training run to resume"):
        train_config_dict(_args(tmp_path / "none", resume=True))
    assert not (tmp_path / "none").exists()
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / CONFIG_FILE).write_text("{not json")
    with pytest.raises(TrainOptionError, match="cannot read"):
        read_saved_config(tmp_path / "bad")


def test_absolute_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert absolute_path("a/../b") == str(tmp_path / "b")
    assert absolute_path("/x/y") == "/x/y"
