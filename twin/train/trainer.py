"""The training loop: two phases, validation each epoch, the best checkpoint kept, resume.

The schedule is the paper's (SPEC, "Fine-tuning"): phase ``head`` trains only the final
classifier (Adam, lr 1e-3), phase ``all`` trains every weight (Adam, lr 1e-4); either may have
zero epochs. Each epoch ends with validation; the checkpoint of the best validation accuracy
(ties: lower loss) is kept in ``OUT/best``, the latest in ``OUT/last``.

Resume. After every chunk of training data (:mod:`twin.train.data`) the run's whole state --
weights, optimizer, epoch, chunk, history -- is written atomically to ``OUT/state.pt``. Every
random draw (visiting order, shuffling, augmentation, dropout) is seeded by (seed, epoch, chunk),
so a run killed and resumed with ``resume=True`` repeats only the interrupted chunk and ends
where an uninterrupted run would.

Output folder: ``config.json``, ``state.pt``, ``last/`` and ``best/`` (checkpoints, see
:mod:`twin.perception.classifier`), ``metrics.json`` (per epoch), ``confusion_val.png``.
"""

from __future__ import annotations

import json
import math
import os
import time
import warnings
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from twin.files import write_atomic, write_json_atomic
from twin.perception.classifier import load_checkpoint
from twin.perception.errors import CheckpointError, TrainingDataError
from twin.perception.network_input import to_input
from twin.perception.networks import get_architecture
from twin.perception.tasks import get_task
from twin.train import distributed, models
from twin.train.checkpoint import save_checkpoint
from twin.train.cpu import amp_advice
from twin.train.data import CropArrays, Prefetcher, SyntheticChunks, load_split
from twin.train.errors import TrainingDivergedError
from twin.train.evaluate import evaluate
from twin.train.plots import draw_confusion, draw_curves
from twin.train.options import CONFIG_FILE, STATE_FILE, check_output_folder, parse_epochs
from twin.train.transforms import TABLE_B1, augment, input_size

__all__ = ["TrainConfig", "parse_epochs", "Trainer", "train", "train_on_dataset", "STATE_FILE",
           "CONFIG_FILE"]

METRICS_FILE = "metrics.json"


@dataclass
class TrainConfig:
    """Everything that decides a training run.

    Attributes:
        task: ``"occupancy"`` or ``"piece"``.
        arch: Architecture name (:data:`twin.perception.networks.ARCHITECTURES`).
        epochs_head: Epochs of phase 1 (head only).
        epochs_all: Epochs of phase 2 (all weights).
        lr_head: Learning rate of phase 1 (paper: 1e-3).
        lr_all: Learning rate of phase 2 (paper: 1e-4).
        batch_size: Crops per step.
        input_scale: Network input size as a share of the crop size (None: the arch's default).
        pretrained: None, ``"imagenet"`` or a weights file (ignored when a base model is given).
        seed: Seed of every random draw.
        chunk_images: Images per chunk of streamed synthetic data.
        amp: bf16 autocast (about twice as fast on GPUs and on CPUs with bf16 instructions;
            slower on other CPUs, where a warning says so: :mod:`twin.train.cpu`).
        augment: Apply the Table B1 augmentation.
        device: ``"auto"``, ``"cpu"`` or ``"cuda"``.
        cosine: Decay each phase's learning rate along a half cosine, epoch by epoch, to a
            hundredth of its start (off: constant, as in the paper).
        cache: Keep streamed crops in memory after the first epoch
            (:class:`twin.train.data.SyntheticChunks`).
        base: The checkpoint this run fine-tunes (recorded, not read here).
        input_hw_fixed: Network input (height, width) when it is given rather than scaled (a
            fine-tuning run keeps its base model's).
        notes: Free-form facts to record with the run (data set, split).
    """

    task: str
    arch: str
    epochs_head: int = 0
    epochs_all: int = 1
    lr_head: float = 1e-3
    lr_all: float = 1e-4
    batch_size: int = 32
    input_scale: float | None = None
    pretrained: str | None = None
    seed: int = 0
    chunk_images: int = 64
    amp: bool = False
    augment: bool = True
    device: str = "auto"
    cosine: bool = False
    cache: bool = False
    base: str | None = None
    input_hw_fixed: list[int] | None = None
    notes: dict = field(default_factory=dict)

    def __post_init__(self):
        get_task(self.task)
        get_architecture(self.arch)
        if self.epochs_head < 0 or self.epochs_all < 0 or self.epochs_head + self.epochs_all == 0:
            raise TrainingDataError("a run needs at least one epoch")
        if self.batch_size <= 0:
            raise TrainingDataError(f"batch size must be positive, got {self.batch_size}")

    @property
    def epochs(self) -> int:
        """All epochs of both phases."""
        return self.epochs_head + self.epochs_all

    def input_hw(self) -> tuple[int, int]:
        """Network input (height, width)."""
        if self.input_hw_fixed is not None:
            h, w = self.input_hw_fixed
            return int(h), int(w)
        arch = get_architecture(self.arch)
        scale = arch.input_scale if self.input_scale is None else self.input_scale
        return input_size(get_task(self.task).crop_hw, scale, arch.min_side)

    def phase(self, epoch: int) -> str:
        """``"head"`` or ``"all"``: the phase of an epoch."""
        return "head" if epoch < self.epochs_head else "all"

    def lr(self, epoch: int) -> float:
        """The learning rate of an epoch."""
        head = epoch < self.epochs_head
        base = self.lr_head if head else self.lr_all
        if not self.cosine:
            return base
        n = self.epochs_head if head else self.epochs_all
        i = epoch if head else epoch - self.epochs_head
        return base * (0.01 + 0.99 * 0.5 * (1 + math.cos(math.pi * i / max(1, n))))

    def to_dict(self) -> dict:
        return asdict(self)

    @staticmethod
    def from_dict(d: dict) -> "TrainConfig":
        return TrainConfig(**d)


def _device(name: str) -> torch.device:
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if name == "cuda" and not torch.cuda.is_available():
        raise TrainingDataError("--device cuda: no CUDA device is available")
    return torch.device(name)


#: The training sums of an epoch (summed over the ranks under torchrun).
SUMS = ("train_loss_sum", "train_correct", "train_seen")


def _seed(*parts: int) -> int:
    return int(np.random.default_rng(list(parts)).integers(2**62))


class Trainer:
    """One training run into an output folder.

    Args:
        cfg: The run's settings.
        out: Output folder (new, or holding this run for ``resume``).
        train_chunks: Training data (:class:`twin.train.data.SyntheticChunks` or
            :class:`~twin.train.data.ArrayChunks`), prepared at ``cfg.input_hw()``.
        val: Validation crops (None: the last epoch is the best).
        base_model: Start from this model (fine-tuning) instead of a new one.
        resume: Continue the run in ``out``.
        progress: Show a progress bar.
        after_chunk: Called with (epoch, chunk) after each chunk's state is saved (tests use it
            to stop a run as a kill would).
        dist: This process's rank under torchrun (:mod:`twin.train.distributed`; default: the
            single process). ``train_chunks`` and ``val`` are then this rank's shares.

    Raises:
        OutputError: ``out`` cannot be written (checked before anything else).
        CheckpointError: ``out`` already holds a run and ``resume`` is false, or its state is
            unreadable.
    """

    def __init__(self, cfg: TrainConfig, out: str | os.PathLike, train_chunks,
                 val: CropArrays | None = None, base_model: nn.Module | None = None,
                 resume: bool = False, progress: bool = True,
                 after_chunk: Callable[[int, int], None] | None = None,
                 dist: distributed.Context = distributed.SINGLE):
        self.cfg, self.out, self.dist = cfg, check_output_folder(out), dist
        self.task = get_task(cfg.task)
        self.chunks, self.val = train_chunks, val
        self.progress, self.after_chunk = progress, after_chunk
        self.device = dist.device(_device(cfg.device))
        self.out.mkdir(parents=True, exist_ok=True)
        state_path = self.out / STATE_FILE
        if state_path.exists() and not resume:
            raise CheckpointError(f"{self.out} already holds a training run: pass --resume to "
                                  f"continue it, or choose another --out")
        advice = amp_advice(self.device.type) if cfg.amp else None
        if advice:
            warnings.warn(advice, RuntimeWarning, stacklevel=2)
        torch.manual_seed(cfg.seed)
        if base_model is not None:
            self.model = base_model
        else:
            self.model = models.build_model(cfg.arch, len(self.task.classes), cfg.pretrained)
        self.model.to(self.device)
        self._net = self.model  # what steps run through: DDP's wrapper under torchrun
        #: Validation crops of all ranks together (the trainer validates when there are any).
        self.val_crops = dist.total(0 if val is None else len(val))
        self.state = {"epoch": 0, "chunk": 0, "history": [], "best": None,
                      "train_loss_sum": 0.0, "train_correct": 0, "train_seen": 0,
                      "epoch_seconds": 0.0}
        self._optimizer_state = None
        #: The best checkpoint's model, loaded when :meth:`run` ends.
        self.best_model: nn.Module | None = None
        if resume and state_path.exists():
            self._load_state(state_path)
        if dist.is_main:
            write_json_atomic(self.out / CONFIG_FILE, cfg.to_dict(), sort_keys=True)

    # -- state ---------------------------------------------------------------------------
    def _load_state(self, path: Path) -> None:
        try:
            saved = torch.load(path, map_location="cpu", weights_only=True)
            self.model.load_state_dict(saved["model"])
            self.state = json.loads(saved["state_json"])
            # States written before the phase was recorded: the phase of the saved epoch.
            phase = saved.get("optimizer_phase") or self.cfg.phase(self.state["epoch"])
            self._optimizer_state = (phase, saved["optimizer"])
            if json.loads(saved["config_json"]) != json.loads(json.dumps(self.cfg.to_dict())):
                raise CheckpointError(f"{path} was made with other settings: resume with the "
                                      f"run's own settings ({self.out / CONFIG_FILE})")
        except CheckpointError:
            raise
        except Exception as exc:  # noqa: BLE001 - a truncated or foreign file
            raise CheckpointError(f"cannot resume from {path}: {exc}") from None

    def _save_state(self, optimizer: torch.optim.Optimizer, phase: str) -> None:
        saved = {"model": {k: v.detach().cpu() for k, v in self.model.state_dict().items()},
                 "optimizer": optimizer.state_dict(), "optimizer_phase": phase,
                 "state_json": json.dumps(self.state),
                 "config_json": json.dumps(self.cfg.to_dict())}
        write_atomic(self.out / STATE_FILE, lambda tmp: torch.save(saved, tmp))

    def _meta(self, extra: dict | None = None) -> dict:
        return {"task": self.cfg.task, "arch": self.cfg.arch, "input_hw": list(self.cfg.input_hw()),
                "training": {**self.cfg.to_dict(), "epochs_done": self.state["epoch"]},
                **(extra or {})}

    # -- phases --------------------------------------------------------------------------
    def _optimizer(self, phase: str) -> torch.optim.Optimizer:
        head = {id(p) for p in models.head_parameters(self.model, self.cfg.arch)}
        for p in self.model.parameters():
            p.requires_grad_(phase == "all" or id(p) in head)
        params = [p for p in self.model.parameters() if p.requires_grad]
        lr = self.cfg.lr_head if phase == "head" else self.cfg.lr_all
        self._net = None  # DDP tracks the parameters trainable when it wraps: wrap anew
        self._net = self.dist.wrap(self.model, self.device)
        return torch.optim.Adam(params, lr=lr)

    def _train_chunk(self, arrays: CropArrays, optimizer, g: torch.Generator) -> None:
        self.model.train()
        order = torch.randperm(len(arrays), generator=g).numpy()
        order, own = self.dist.pad_order(order)  # as many steps as every other rank
        s = self.state
        before = {k: s[k] for k in SUMS}
        bs = self.cfg.batch_size
        for i in range(0, len(order), bs):
            idx = order[i:i + bs]
            if len(idx) < 2 and len(order) > 1:  # a batch of one upsets batch norm
                continue
            batch = torch.from_numpy(arrays.x[idx])
            if self.cfg.augment:
                batch = augment(batch, g, TABLE_B1)
            x = to_input(batch).to(self.device)
            y = torch.from_numpy(arrays.y[idx]).to(self.device)
            with torch.autocast(self.device.type, dtype=torch.bfloat16, enabled=self.cfg.amp):
                logits = self._net(x)
            loss = F.cross_entropy(logits.float(), y)
            if not torch.isfinite(loss):
                raise TrainingDivergedError(
                    f"the training loss is {float(loss.detach())} in epoch {self.state['epoch'] + 1}, chunk "
                    f"{self.state['chunk'] + 1}: the state of the last chunk is kept in "
                    f"{self.out / STATE_FILE}; "
                    + ("bf16 autocast (--amp) is the likely cause: run without it"
                       if self.cfg.amp else "try a lower learning rate"))
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            n = max(0, min(len(idx), own - i))  # the rank's own crops, not the repeats
            s["train_loss_sum"] += float(loss.detach()) * n
            s["train_correct"] += int((logits.argmax(1)[:n] == y[:n]).sum())
            s["train_seen"] += n
        self.dist.agree_sums(s, before, SUMS)

    def _end_epoch(self, epoch: int, phase: str, seconds: float) -> None:
        s = self.state
        seen = max(1, s["train_seen"])
        record = {"epoch": epoch + 1, "phase": phase, "lr": self.cfg.lr(epoch),
                  "train_loss": s["train_loss_sum"] / seen, "train_accuracy": s["train_correct"] / seen,
                  "train_crops": s["train_seen"], "seconds": round(seconds, 2),
                  "crops_per_s": round(s["train_seen"] / max(seconds, 1e-9), 1)}
        if self.val_crops:
            self.dist.same_buffers(self.model)  # every rank validates rank 0's batch-norm stats
            ev = self.dist.combine(evaluate(self.model, self.val, self.task.classes, self.device,
                                            self.cfg.amp))
            record.update(val_loss=ev["loss"], val_accuracy=ev["accuracy"], val_errors=ev["errors"])
        s["history"].append(record)
        key = (record.get("val_accuracy", 0.0), -record.get("val_loss", 0.0))
        best = s["best"]
        if best is None or self.val is None or key > (best["val_accuracy"], -best["val_loss"]):
            s["best"] = {"epoch": epoch + 1, "val_accuracy": record.get("val_accuracy", 0.0),
                         "val_loss": record.get("val_loss", 0.0)}
            if self.dist.is_main:
                save_checkpoint(self.out / "best", self.model,
                                self._meta({"metrics": {"val": s["best"]}}))
        s.update(train_loss_sum=0.0, train_correct=0, train_seen=0, epoch_seconds=0.0)
        if self.dist.is_main:
            write_json_atomic(self.out / METRICS_FILE, {"config": self.cfg.to_dict(),
                                                        "history": s["history"],
                                                        "best": s["best"]}, sort_keys=True)

    # -- run -----------------------------------------------------------------------------
    def run(self) -> dict:
        """Train to the end (or on from where the saved state stopped).

        Returns:
            The summary: history, best epoch, validation metrics of the best checkpoint, seconds.
        """
        cfg, s = self.cfg, self.state
        n_chunks = len(self.chunks)
        bar = None
        if self.progress and self.dist.is_main:
            from tqdm import tqdm
            bar = tqdm(total=cfg.epochs * n_chunks, initial=s["epoch"] * n_chunks + s["chunk"],
                       unit="chunk", desc=f"train {cfg.task} {cfg.arch}", dynamic_ncols=True)
        prefetch = Prefetcher(self.chunks)
        optimizer, phase = None, None
        started = time.perf_counter()
        try:
            while s["epoch"] < cfg.epochs:
                epoch = s["epoch"]
                if cfg.phase(epoch) != phase:
                    phase = cfg.phase(epoch)
                    optimizer = self._optimizer(phase)
                    if self._optimizer_state is not None:
                        saved_phase, saved = self._optimizer_state
                        if saved_phase == phase:  # a kill at a phase's end saved the old one's
                            optimizer.load_state_dict(saved)
                        self._optimizer_state = None
                for group in optimizer.param_groups:
                    group["lr"] = cfg.lr(epoch)
                while s["chunk"] < n_chunks:
                    k = s["chunk"]
                    t0 = time.perf_counter()
                    arrays = prefetch.get(epoch, k)
                    nxt = (epoch, k + 1) if k + 1 < n_chunks else (epoch + 1, 0)
                    if nxt[0] < cfg.epochs:
                        prefetch.request(*nxt)
                    seed = _seed(cfg.seed, epoch, k, *self.dist.seed_parts)
                    torch.manual_seed(seed)
                    g = torch.Generator().manual_seed(seed)
                    self._train_chunk(arrays, optimizer, g)
                    s["chunk"] = k + 1
                    s["epoch_seconds"] += time.perf_counter() - t0
                    if bar is not None:
                        seen = max(1, s["train_seen"])
                        bar.set_postfix(loss=f"{s['train_loss_sum'] / seen:.4f}",
                                        acc=f"{s['train_correct'] / seen:.4f}", refresh=False)
                        bar.update(1)
                    if s["chunk"] == n_chunks:
                        self._end_epoch(epoch, phase, s["epoch_seconds"])
                        s["epoch"], s["chunk"] = epoch + 1, 0
                    if self.dist.is_main:
                        self._save_state(optimizer, phase)
                    if self.after_chunk is not None:
                        self.after_chunk(epoch, k)
                    if s["chunk"] == 0:
                        break
        finally:
            prefetch.close()
            if bar is not None:
                bar.close()
        if self.dist.is_main:
            save_checkpoint(self.out / "last", self.model, self._meta())
        summary = {"history": s["history"], "best": s["best"],
                   "seconds_this_run": round(time.perf_counter() - started, 1),
                   "seconds_training": round(sum(h["seconds"] for h in s["history"]), 1),
                   "input_hw": list(cfg.input_hw()), "device": str(self.device)}
        if self.dist.enabled:
            summary["world_size"] = self.dist.world_size
        self.dist.barrier()  # rank 0 has written best/
        self.best_model, _ = load_checkpoint(self.out / "best", self.device)
        if self.val_crops:
            ev = self.dist.combine(evaluate(self.best_model, self.val, self.task.classes,
                                            self.device, cfg.amp))
            if self.dist.is_main:
                draw_confusion(np.array(ev["confusion"]), self.task.classes,
                               self.out / "confusion_val.png",
                               f"{cfg.task} {cfg.arch} (validation)")
            summary["val"] = {k: v for k, v in ev.items() if k != "pred"}
        if not self.dist.is_main:
            return summary  # rank 0 writes the run's files

        draw_curves(s["history"], self.out / "curves.png", f"{cfg.task} {cfg.arch}")
        write_json_atomic(self.out / "summary.json", summary, sort_keys=True)
        return summary


def train(cfg: TrainConfig, out: str | os.PathLike, train_chunks, val: CropArrays | None = None,
          **kwargs) -> dict:
    """Run :class:`Trainer` (see there) and return its summary."""
    return Trainer(cfg, out, train_chunks, val, **kwargs).run()


def train_on_dataset(cfg: TrainConfig, out: str | os.PathLike, *, resume: bool = False,
                     progress: bool = True) -> dict:
    """Train on a ``twin datagen`` folder: its train split streamed, its val split held.

    The folder and the image limits are the run's notes: ``data``, and optionally ``max_train``
    and ``max_val`` (the first images of each split).

    The output folder is checked writable before the data set is opened. Under torchrun
    (:mod:`twin.train.distributed`) each process joins the process group, reads its rank's share
    of the splits and trains its part of every step; the group is left at the end.

    Returns:
        The :class:`Trainer` summary.
    """
    check_output_folder(out)
    notes = cfg.notes
    if "data" not in notes:
        raise TrainingDataError("the run's notes name no data set folder ('data')")
    task, hw = get_task(cfg.task), cfg.input_hw()
    dist = distributed.from_environment()
    with dist.session(dist.device(_device(cfg.device))):
        share = {"rank": dist.rank, "world_size": dist.world_size} if dist.enabled else {}
        chunks = SyntheticChunks(notes["data"], "train", task, hw, cfg.chunk_images, cfg.seed,
                                 notes.get("max_train"), cache=cfg.cache, **share)
        val = load_split(notes["data"], "val", task, hw, notes.get("max_val"), **share)
        return Trainer(cfg, out, chunks, val, resume=resume, progress=progress,
                       dist=dist).run()
