"""Training under torchrun (twin.train.distributed): the ranks' shares of an epoch, the
environment torchrun sets, and two real torchrun processes on the CPU (gloo) that train, write a
checkpoint of the single process's format, and resume a run another process saved."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from twin.cli import main
from twin.perception.classifier import META_FILE, MODEL_FILE, load_checkpoint
from twin.perception.tasks import get_task
from twin.train.data import SyntheticChunks, load_split, split_indices
from twin.train.distributed import SINGLE, Context, backend_for, from_environment, rank_share
from twin.train.options import STATE_FILE

#: The runs' settings: 8 training images in chunks of 3 (3, 3, 2), so that the two ranks hold
#: 2 and 1 images of a chunk, 1 and 1 of the last; the one validation image is rank 0's alone.
CHUNK = 3
TORCHRUN = Path(sys.executable).with_name("torchrun")


def test_rank_shares_are_disjoint_and_cover_a_chunk():
    chunk = np.array([7, 3, 9, 1, 4])
    for world in (2, 3, 5):
        shares = [rank_share(chunk, r, world) for r in range(world)]
        assert sorted(np.concatenate(shares).tolist()) == sorted(chunk.tolist())
        assert max(map(len, shares)) - min(map(len, shares)) <= 1
    assert np.array_equal(rank_share(chunk, 0, 1), chunk)
    # Fewer images than ranks: the ranks without one of their own repeat one, none is empty.
    assert [rank_share(np.array([5, 6]), r, 4).tolist() for r in range(4)] == [[5], [6], [5], [6]]


def test_the_ranks_read_disjoint_images_covering_every_epoch(tiny):
    task = get_task("occupancy")
    ranks = [SyntheticChunks(tiny, "train", task, (32, 32), CHUNK, seed=5, rank=r, world_size=2)
             for r in range(2)]
    single = SyntheticChunks(tiny, "train", task, (32, 32), CHUNK, seed=5)
    assert len(ranks[0]) == len(ranks[1]) == len(single)  # the same chunks: the unit of resume
    for epoch in (0, 1):
        seen = [np.concatenate([c.chunk_indices(epoch, k) for k in range(len(c))]) for c in ranks]
        assert not set(seen[0]) & set(seen[1])
        assert sorted(np.concatenate(seen).tolist()) == sorted(split_indices(tiny, "train"))
        for k in range(len(single)):  # each chunk is split, not the epoch
            both = np.concatenate([c.chunk_indices(epoch, k) for c in ranks])
            assert sorted(both.tolist()) == sorted(single.chunk_indices(epoch, k).tolist())
    assert not np.array_equal(ranks[0].chunk_indices(0, 0), ranks[0].chunk_indices(1, 0))
    val = [load_split(tiny, "val", task, (32, 32), rank=r, world_size=2) for r in range(2)]
    assert [len(v) for v in val] == [64, 0]  # one val image: rank 0's; no repeats in validation


def test_the_environment_torchrun_sets():
    assert from_environment({}) is SINGLE and from_environment({"WORLD_SIZE": "1"}) is SINGLE
    ctx = from_environment({"WORLD_SIZE": "4", "RANK": "3", "LOCAL_RANK": "1"})
    assert (ctx.world_size, ctx.rank, ctx.local_rank, ctx.enabled, ctx.is_main) == (4, 3, 1,
                                                                                    True, False)
    assert ctx.device(torch.device("cuda")) == torch.device("cuda", 1)
    assert ctx.device(torch.device("cpu")) == torch.device("cpu")
    assert backend_for(torch.device("cpu")) == "gloo"
    assert backend_for(torch.device("cuda", 1)) == "nccl"
    # The single process: nothing split, padded or summed, and its seeds are the old ones.
    order = np.array([2, 0, 1])
    assert SINGLE.pad_order(order) == (order, 3) and SINGLE.seed_parts == ()
    ev = {"n": 3, "loss": 0.5}
    assert SINGLE.combine(ev) is ev and Context(2, 1).seed_parts == (2, 1)


def _train_args(tiny, out, *extra):
    return ["train", "--data", str(tiny), "--task", "occupancy", "--arch", "small_cnn",
            "--input-scale", "0.32", "--out", str(out), "--no-progress", "--json",
            "--chunk-images", str(CHUNK), *extra]


def _torchrun(args: list[str], timeout: float = 150) -> subprocess.CompletedProcess:
    """``torchrun --standalone --nproc_per_node 2 -m twin.cli ARGS`` on the CPU; every process it
    started is gone when this returns (its session is killed after a timeout)."""
    if not TORCHRUN.is_file():
        pytest.skip(f"no torchrun beside {sys.executable}")
    env = {k: v for k, v in os.environ.items()
           if k not in ("WORLD_SIZE", "RANK", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT")}
    env.update(OMP_NUM_THREADS="1", CUDA_VISIBLE_DEVICES="")
    command = [str(TORCHRUN), "--standalone", "--nproc_per_node", "2", "-m", "twin.cli", *args]
    proc = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=timeout)
    finally:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # whatever of the session is still there
        except ProcessLookupError:
            pass
        proc.wait()
    with pytest.raises(ProcessLookupError):
        os.killpg(proc.pid, 0)  # no worker left behind
    return subprocess.CompletedProcess(command, proc.returncode, out, err)


def _weights(folder: Path) -> dict:
    return {k: (tuple(v.shape), v.dtype) for k, v in
            torch.load(folder / MODEL_FILE, weights_only=True).items()}


def _format(meta: dict) -> dict:
    """What a checkpoint's description says about its format (not its run's figures)."""
    return {"keys": sorted(meta), "training": sorted(meta["training"]),
            **{k: meta[k] for k in ("format", "version", "arch", "task", "classes", "input_hw",
                                    "crop_hw", "crop_geometry", "normalization")}}


@pytest.mark.slow
def test_two_torchrun_processes_train_an_epoch_in_the_single_process_format(tiny, tmp_path,
                                                                            capsys):
    assert main(_train_args(tiny, tmp_path / "one", "--epochs", "1+1")) == 0
    single = json.loads(capsys.readouterr().out)
    done = _torchrun(_train_args(tiny, tmp_path / "ddp", "--epochs", "1+1"))
    assert done.returncode == 0, done.stderr[-3000:]
    summary = json.loads(done.stdout)  # rank 0 alone prints: one JSON document
    assert summary["world_size"] == 2 and [h["phase"] for h in summary["history"]] == ["head",
                                                                                      "all"]
    # Each epoch's 8 images x 64 squares once: the ranks' shares covered it without overlap,
    # the repeats that even out their steps are not counted, and the ranks' sums were added.
    assert [h["train_crops"] for h in summary["history"]] == [512, 512]
    assert single["history"][0]["train_crops"] == 512
    assert summary["val"]["n"] == 64 and np.sum(summary["val"]["confusion"]) == 64
    for name in ("best", "last"):
        ddp, one = tmp_path / "ddp" / name, tmp_path / "one" / name
        assert _weights(ddp) == _weights(one)  # the unwrapped module's keys: no "module."
        assert _format(json.loads((ddp / META_FILE).read_text())) == _format(
            json.loads((one / META_FILE).read_text()))
        model, meta = load_checkpoint(ddp, "cpu")
        assert meta["training"] == load_checkpoint(one, "cpu")[1]["training"]  # same settings
        assert model(torch.zeros(2, 3, 32, 32)).shape == (2, 2)
    assert sorted(p.name for p in (tmp_path / "ddp").iterdir()) == sorted(
        p.name for p in (tmp_path / "one").iterdir())


@pytest.mark.slow
def test_a_run_saved_by_one_process_resumes_under_torchrun(tiny, tmp_path):
    from twin.train.trainer import TrainConfig, Trainer

    task, hw = get_task("occupancy"), (32, 32)
    cfg = TrainConfig(task="occupancy", arch="small_cnn", epochs_all=2, chunk_images=CHUNK,
                      input_scale=0.32, notes={"data": str(tiny)})
    assert cfg.input_hw() == hw

    class Killed(Exception):
        pass

    def kill(epoch, chunk):
        if (epoch, chunk) == (0, 1):
            raise Killed

    with pytest.raises(Killed):
        Trainer(cfg, tmp_path / "run", SyntheticChunks(tiny, "train", task, hw, CHUNK),
                load_split(tiny, "val", task, hw), progress=False, after_chunk=kill).run()
    saved = json.loads(torch.load(tmp_path / "run" / STATE_FILE, weights_only=True)["state_json"])
    assert (saved["epoch"], saved["chunk"], saved["train_seen"]) == (0, 2, 6 * 64)
    done = _torchrun(["train", "--out", str(tmp_path / "run"), "--resume", "--no-progress",
                      "--json"])
    assert done.returncode == 0, done.stderr[-3000:]
    history = json.loads(done.stdout)["history"]
    # The first epoch went on from its third chunk (6 images counted before the kill, the last
    # 2 by the two ranks): restarted, it would count 6 more; the second epoch is whole.
    assert [h["train_crops"] for h in history] == [512, 512]
    state = torch.load(tmp_path / "run" / STATE_FILE, weights_only=True)
    assert json.loads(state["state_json"])["epoch"] == 2
    model, meta = load_checkpoint(tmp_path / "run" / "last", "cpu")
    assert meta["training"]["epochs_done"] == 2


def test_finetune_refuses_to_run_under_torchrun(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("WORLD_SIZE", "2")
    assert main(["finetune", "--data", str(tmp_path), "--base", str(tmp_path), "--epochs", "1",
                 "--out", str(tmp_path / "ft")]) == 2
    assert "start it without torchrun" in capsys.readouterr().err
    assert not (tmp_path / "ft").exists()
