"""``twin train`` and ``twin finetune`` (twin.train.commands): end to end, their errors as one
line, --resume against the saved options, runs resumable from another working folder, and every
cheap check made before torch is imported."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from twin.cli import main
from twin.train.options import CONFIG_FILE, STATE_FILE


def _train(tiny, out, *extra):
    return ["train", "--data", str(tiny), "--task", "occupancy", "--arch", "small_cnn",
            "--input-scale", "0.32", "--epochs", "0+1", "--out", str(out), "--no-progress",
            "--json", "--chunk-images", "4", "--max-train", "4", "--max-val", "1", *extra]


def _files(folder: Path) -> dict:
    return {p.relative_to(folder): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_train_command_end_to_end_and_its_errors(tiny, tmp_path, capsys):
    out = tmp_path / "occ"
    args = ["train", "--data", str(tiny), "--task", "occupancy", "--arch", "small_cnn",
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


@pytest.fixture(scope="module")
def small_run(tiny, tmp_path_factory):
    """A finished one-epoch small_cnn run started from the data set's parent with --data tiny."""
    out = tmp_path_factory.mktemp("small") / "run"
    cwd = os.getcwd()
    os.chdir(tiny.parent)
    try:
        assert main(_train("tiny", out)) == 0
    finally:
        os.chdir(cwd)
    return out


def test_a_run_stores_its_data_folder_absolute(small_run, tiny):
    saved = json.loads((small_run / CONFIG_FILE).read_text())
    assert saved["notes"]["data"] == str(tiny) and Path(saved["notes"]["data"]).is_absolute()
    assert (saved["arch"], saved["epochs_all"], saved["chunk_images"]) == ("small_cnn", 1, 4)


def test_resume_refuses_a_given_option_that_differs_and_changes_nothing(small_run, tiny,
                                                                       capsys):
    before = _files(small_run)
    for option, value, shown in [("--epochs", "0+2", "made with 0+1, not 0+2"),
                                 ("--arch", "resnet18", "made with small_cnn, not resnet18"),
                                 ("--task", "piece", "made with occupancy, not piece"),
                                 ("--data", str(tiny.parent), f"made with {tiny}, not")]:
        args = ["train", "--out", str(small_run), "--resume", "--no-progress", option, value]
        assert main(args) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"twin: error: {option}: the run in ") and shown in err, err
        assert err.count("\n") == 1
    assert _files(small_run) == before


def test_resume_from_another_working_folder_with_the_saved_options(small_run, tiny, tmp_path,
                                                                   monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # "tiny" means nothing here
    capsys.readouterr()
    assert main(["train", "--out", str(small_run), "--resume", "--no-progress", "--json",
                 "--arch", "small_cnn", "--data", str(tiny)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert len(summary["history"]) == 1 and summary["best"]["epoch"] == 1


def test_an_old_run_with_a_relative_data_folder_resumes_from_its_working_folder(
        small_run, tiny, tmp_path, monkeypatch, capsys):
    # A run saved before paths were made absolute: its config and state hold "tiny".
    import shutil

    import torch

    old = tmp_path / "old"
    shutil.copytree(small_run, old)
    config = json.loads((small_run / CONFIG_FILE).read_text())
    config["notes"]["data"] = "tiny"
    (old / CONFIG_FILE).write_text(json.dumps(config))
    state = torch.load(small_run / STATE_FILE, weights_only=True)
    state["config_json"] = json.dumps(config)
    torch.save(state, old / STATE_FILE)
    monkeypatch.chdir(tiny.parent)
    assert main(["train", "--out", str(old), "--resume", "--no-progress", "--json"]) == 0
    assert json.loads((old / CONFIG_FILE).read_text())["notes"]["data"] == "tiny"
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    assert main(["train", "--out", str(old), "--resume", "--no-progress"]) == 2
    assert "the run's data set folder tiny: no such folder" in capsys.readouterr().err


def test_resume_of_nothing_and_an_unwritable_out_are_one_line(tiny, tmp_path, capsys):
    assert main(["train", "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "holds no training run to resume" in capsys.readouterr().err
    assert not (tmp_path / "none").exists()
    (tmp_path / "file").write_text("x")
    assert main(_train(tiny, tmp_path / "file" / "run")) == 2
    err = capsys.readouterr().err
    assert err.startswith("twin: error: --out ") and "not a writable folder" in err
    assert main(["train", "--out", str(tmp_path / "new")]) == 2
    assert "required for a new run" in capsys.readouterr().err


# Each row: arguments, a text the one error line must hold. Run in a fresh process that never
# imports torch by itself, and checks that torch is still not loaded after each command failed.
CHEAP = [
    (["train", "--data", "{tmp}", "--task", "piece", "--arch", "small_cnn", "--epochs", "0+0",
      "--out", "{tmp}/a"], "epochs must be HEAD+ALL"),
    (["train", "--epochs", "x", "--data", "{tmp}", "--task", "piece", "--arch", "vgg11",
      "--out", "{tmp}/a"], "epochs must be HEAD+ALL"),
    (["train", "--epochs", "1", "--data", "{tmp}", "--task", "piece", "--arch", "vgg11",
      "--out", "{tmp}/a"], "invalid choice: 'vgg11'"),
    (["train", "--data", "{tmp}/none", "--task", "piece", "--arch", "small_cnn", "--epochs", "1",
      "--out", "{tmp}/a"], "--data {tmp}/none: no such folder"),
    (["train", "--data", "{tmp}", "--task", "piece", "--arch", "small_cnn", "--epochs", "1",
      "--out", "{tmp}/file/a"], "--out {tmp}/file/a: cannot create it"),
    (["train", "--out", "{tmp}/saved", "--resume", "--epochs", "3"],
     "--epochs: the run in {tmp}/saved was made with 0+1, not 0+3"),
    (["train", "--out", "{tmp}/a", "--resume"], "holds no training run to resume"),
    (["finetune", "--data", "{tmp}", "--base", "{tmp}/nobase", "--epochs", "1",
      "--out", "{tmp}/file/ft"], "--out {tmp}/file/ft: cannot create it"),
    (["finetune", "--data", "{tmp}/none", "--base", "{tmp}", "--epochs", "1",
      "--out", "{tmp}/ft"], "--data {tmp}/none: no such folder"),
    (["finetune", "--data", "{tmp}", "--base", "{tmp}/nobase", "--epochs", "1",
      "--out", "{tmp}/ft"], "--base {tmp}/nobase: not a checkpoint"),
    (["finetune", "--data", "{tmp}", "--base", "{tmp}", "--epochs", "1", "--game", "{tmp}/g",
      "--out", "{tmp}/ft"], "--game {tmp}/g: no such folder"),
    (["finetune", "--data", "{tmp}", "--base", "{tmp}", "--epochs", "1+-1",
      "--out", "{tmp}/ft"], "epochs must be HEAD+ALL"),
]

SCRIPT = """
import contextlib, io, json, sys
from twin.cli import main
rows = []
for args in json.loads(sys.argv[1]):
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = main(args)
    rows.append([status, err.getvalue(), "torch" in sys.modules])
print(json.dumps(rows))
"""


def test_cheap_errors_come_before_torch_is_imported(tmp_path):
    (tmp_path / "file").write_text("x")
    (tmp_path / "saved").mkdir()
    (tmp_path / "saved" / CONFIG_FILE).write_text(json.dumps(
        {"task": "piece", "arch": "small_cnn", "epochs_head": 0, "epochs_all": 1,
         "notes": {"data": str(tmp_path)}}))
    fill = lambda text: text.replace("{tmp}", str(tmp_path))  # noqa: E731
    argv = [[fill(a) for a in args] for args, _ in CHEAP]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", SCRIPT, json.dumps(argv)], env=env,
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = json.loads(done.stdout)
    for (args, expected), (status, err, torch_loaded) in zip(CHEAP, rows):
        assert status == 2, (args, err)
        assert err.startswith("twin: error: ") and err.count("\n") == 1, (args, err)
        assert fill(expected) in err, (args, err)
        assert not torch_loaded, (args, "torch was imported before the error")
    assert (tmp_path / "file").read_text() == "x"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "saved"]  # nothing made


@pytest.mark.slow
def test_finetune_command_and_its_errors(finetune_sets, tmp_path, capsys):
    ps, game, base = finetune_sets
    assert main(["finetune", "--data", str(ps), "--base", str(base), "--key-squares", "3x3",
                 "--train-set", "d", "--epochs", "1+1", "--out", str(tmp_path / "a"),
                 "--no-progress", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["key_squares"] == "3x3" and out["epochs"] == [1, 1]
    assert main(["finetune", "--data", str(ps), "--base", str(tmp_path / "nothing"),
                 "--epochs", "1+1", "--out", str(tmp_path / "b")]) == 2
    assert "not a checkpoint" in capsys.readouterr().err
    assert main(["finetune", "--data", str(ps), "--base", str(base), "--epochs", "1+1",
                 "--key-squares", "5x5", "--out", str(tmp_path / "c")]) == 2
    assert "5x5" in capsys.readouterr().err
    (tmp_path / "file").write_text("x")
    assert main(["finetune", "--data", str(ps), "--base", str(base), "--epochs", "1+1",
                 "--out", str(tmp_path / "file" / "d")]) == 2
    assert "not a writable folder" in capsys.readouterr().err
