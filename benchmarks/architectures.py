"""Benchmark: classifier architectures and input sizes on this CPU, by measurement (issue 14).

For one task (``piece`` or ``occupancy``) and a ``twin datagen`` folder, each cell of a grid of
architectures x input sizes is trained from scratch for a fixed wall-clock budget on the same
training crops, then measured:

* training crops/s: crops stepped through / training seconds (augmentation, forward, backward
  and Adam step: the trainer's step, :meth:`twin.train.trainer.Trainer._train_chunk`);
* inference crops/s: the eval-mode model made into recognition's network
  (:func:`twin.perception.networks.inference_network`, channels-last input) over the
  validation crops, with ``torch.set_num_threads(1)`` (and each other ``--threads`` count);
* validation accuracy after the budget, on the crops of the val split's first ``--max-val``
  images (predicted by that same inference network);
* the number of parameters.

The trainer (:class:`twin.train.trainer.Trainer`) stops on epochs, not on time, so the cells
run a small loop of their own with its step: the Table B1 augmentation
(:func:`twin.train.transforms.augment`), :func:`twin.perception.network_input.to_input`,
cross-entropy, Adam at a constant learning rate (``--lr``, 2e-3), batches of ``--batch-size``
(32), batch norm spared batches of one. The crops are cut once, before any cell, with the
project's own functions (:func:`twin.train.data.sample_crops`, the trainer's reader) at the
crop's full size, then resized (:func:`twin.perception.network_input.prepare_crops`) to every
input size of the grid and held in memory: every cell trains on the same crops of the train
split's first ``--max-train`` images, and spends its budget training, not decoding.

Input sizes (``--scales``): a share of the task's crop (100 x 100 px occupancy, 200 x 100 px
piece; the architecture's smallest side kept, as ``twin train --input-scale`` does) or an
explicit ``HxW``.

Prints a markdown table and writes ``benchmarks/results/architectures_<task>.json`` (machine,
command line, settings, rows).

Run: ``python benchmarks/architectures.py --data /work/data/f2k`` (piece, 4 architectures x
2 scales x 120 s) or ``... --task occupancy``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from twin.perception.tasks import ARCHITECTURE_NAMES, TASKS

RESULTS = Path(__file__).resolve().parent / "results"
DEFAULT_ARCHS = ("small_cnn", "mobilenet_v3_small", "resnet18", "resnet34")
DEFAULT_SCALES = "0.5,0.64"
#: Table columns: (heading, row key, format).
COLUMNS = (("arch", "arch", "{}"), ("input HxW", "input_hw", "{0[0]}x{0[1]}"),
           ("params", "params", "{:,}"), ("train crops/s", "train_crops_per_s", "{:.1f}"))


class UsageError(Exception):
    """A bad command line: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line."""

    def error(self, message: str):  # noqa: D401 - argparse's signature
        raise UsageError(message)


def parse_size(text: str) -> float | tuple[int, int]:
    """Parse one input size: a scale (``0.5``) or an explicit ``HxW`` (``100x50``).

    Raises:
        UsageError: Neither a positive scale of at most 4 nor two positive integers.
    """
    text = text.strip()
    if "x" in text.lower():
        parts = text.lower().split("x")
        try:
            h, w = (int(p) for p in parts)
        except ValueError:
            raise UsageError(f"input size {text!r} is not HxW (e.g. 100x50)") from None
        if h < 1 or w < 1 or len(parts) != 2:
            raise UsageError(f"input size {text!r}: both sides must be positive")
        return h, w
    try:
        scale = float(text)
    except ValueError:
        raise UsageError(f"input size {text!r} is neither a scale (0.5) nor HxW (100x50)") from None
    if not (0 < scale <= 4) or not math.isfinite(scale):
        raise UsageError(f"input scale {text!r} must be above 0 and at most 4")
    return scale


def _list(text: str, what: str) -> list[str]:
    items = [t.strip() for t in text.split(",")]
    if not all(items):
        raise UsageError(f"--{what} {text!r}: an empty item")
    if len(set(items)) != len(items):
        raise UsageError(f"--{what} {text!r}: an item given twice")
    return items


def _positive(name: str, value, minimum=1) -> None:
    if not value >= minimum:
        raise UsageError(f"--{name} must be at least {minimum}, not {value}")


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Parse and check the command line (cheap checks, before torch is imported).

    Adds ``archs`` (list of names), ``sizes`` (list of scales or (h, w)), ``threads`` (list of
    ints) and ``out`` (a Path) to the namespace.

    Raises:
        UsageError: A bad option, an unknown architecture, a bad size, a data folder that is
            not there.
    """
    p = _Parser(description="Architectures x input sizes: training and inference crops/s and "
                "validation accuracy after a fixed wall-clock budget, on this CPU.")
    p.add_argument("--data", required=True, metavar="DIR", help="a 'twin datagen' folder")
    p.add_argument("--task", choices=tuple(TASKS), default="piece")
    p.add_argument("--archs", default=",".join(DEFAULT_ARCHS),
                   help=f"comma-separated, of: {', '.join(ARCHITECTURE_NAMES)}")
    p.add_argument("--scales", default=DEFAULT_SCALES, metavar="S,S|HxW,...",
                   help="input sizes: shares of the crop size, or explicit HxW (default "
                        f"{DEFAULT_SCALES})")
    p.add_argument("--budget-s", type=float, default=120.0, help="training seconds per cell (120)")
    p.add_argument("--max-train", type=int, default=300,
                   help="train on the crops of the train split's first N images (300)")
    p.add_argument("--max-val", type=int, default=60,
                   help="validate on the crops of the val split's first N images (60)")
    p.add_argument("--batch-size", type=int, default=32, help="training crops per step (32)")
    p.add_argument("--infer-batch", type=int, default=256,
                   help="inference batch (256, as recognition's Classifier)")
    p.add_argument("--lr", type=float, default=2e-3, help="Adam's learning rate (2e-3)")
    p.add_argument("--threads", default="1",
                   help="torch threads for the inference timing, comma-separated (1; e.g. 1,2)")
    p.add_argument("--train-threads", type=int, default=None,
                   help="torch threads for training (default: torch's, i.e. OMP_NUM_THREADS "
                        "or the cores)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-augment", action="store_true", help="train without Table B1")
    p.add_argument("--out", default=None, metavar="FILE",
                   help="JSON output (default benchmarks/results/architectures_<task>.json)")
    args = p.parse_args(argv)
    args.archs = _list(args.archs, "archs")
    for name in args.archs:
        if name not in ARCHITECTURE_NAMES:
            raise UsageError(f"unknown architecture {name!r}: choose from "
                             f"{', '.join(ARCHITECTURE_NAMES)}")
    args.sizes = [parse_size(s) for s in _list(args.scales, "scales")]
    if not (args.budget_s > 0 and math.isfinite(args.budget_s)):
        raise UsageError(f"--budget-s must be a positive number of seconds, not {args.budget_s}")
    if not (args.lr > 0 and math.isfinite(args.lr)):
        raise UsageError(f"--lr must be positive, not {args.lr}")
    for name in ("max_train", "max_val", "infer_batch"):
        _positive(name.replace("_", "-"), getattr(args, name))
    _positive("batch-size", args.batch_size, 2)  # a batch of one upsets batch norm
    if args.train_threads is not None:
        _positive("train-threads", args.train_threads)
    try:
        args.threads = [int(t) for t in _list(args.threads, "threads")]
    except ValueError:
        raise UsageError(f"--threads {args.threads!r}: not comma-separated integers") from None
    for t in args.threads:
        _positive("threads", t)
    if not Path(args.data).is_dir():
        raise UsageError(f"--data {args.data}: no such folder")
    if not (Path(args.data) / "manifest.json").is_file():
        raise UsageError(f"--data {args.data}: not a 'twin datagen' folder (no manifest.json)")
    args.out = Path(args.out) if args.out else RESULTS / f"architectures_{args.task}.json"
    if args.out.is_dir():
        raise UsageError(f"--out {args.out}: is a folder, give a file name")
    return args


def cell_input_hw(task: str, arch: str, size: float | tuple[int, int]) -> tuple[int, int]:
    """The network input (h, w) of a cell: an explicit size, or the crop scaled as
    ``twin train --input-scale`` scales it (the architecture's smallest side kept)."""
    if isinstance(size, tuple):
        return size
    from twin.perception.networks import get_architecture
    from twin.train.transforms import input_size

    return input_size(TASKS[task].crop_hw, size, get_architecture(arch).min_side)


def _fmt(value, spec: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return spec.format(value)


def format_table(rows: list[dict], threads: list[int]) -> str:
    """The rows as a markdown table (one inference column per thread count)."""
    columns = list(COLUMNS)
    for t in threads:
        columns.append((f"infer crops/s ({t} thr)", f"infer_crops_per_s_{t}t", "{:.1f}"))
    columns += [("val accuracy", "val_accuracy", "{:.2%}"), ("crops seen", "crops_seen", "{:,}")]
    lines = ["| " + " | ".join(c[0] for c in columns) + " |",
             "|" + "|".join("---" if i < 2 else "---:" for i in range(len(columns))) + "|"]
    for row in rows:
        lines.append("| " + " | ".join(_fmt(row.get(key), spec) for _, key, spec in columns)
                     + " |")
    return "\n".join(lines)


# -- the work (torch imported only from here on) --------------------------------------------

def cut_crops(folder: str, split: str, task_name: str, max_images: int,
              sizes: list[tuple[int, int]]) -> tuple[dict, dict]:
    """Cut the crops of a split's first images once, and resize them to every input size.

    Returns:
        ({(h, w): CropArrays}, facts: images, crops, seconds).
    """
    from twin.datagen.reader import SyntheticDataset
    from twin.perception.network_input import prepare_crops
    from twin.train.data import CropArrays, sample_crops, split_indices

    task = TASKS[task_name]
    t0 = time.perf_counter()
    indices = split_indices(folder, split, max_images)
    parts: dict[tuple[int, int], list] = {hw: [] for hw in sizes}
    with SyntheticDataset(folder) as ds:
        for i in indices:
            full = sample_crops(ds.sample(i), task, task.crop_hw, i)  # the crop's own size
            for hw in sizes:
                parts[hw].append(CropArrays(prepare_crops(full.x, hw), full.y, full.sample,
                                            full.square))
    arrays = {hw: CropArrays.concat(p, hw) for hw, p in parts.items()}
    n = len(next(iter(arrays.values()))) if arrays else 0
    return arrays, {"images": len(indices), "crops": n,
                    "seconds": round(time.perf_counter() - t0, 1)}


def train_for(model, arrays, budget_s: float, batch_size: int, lr: float, seed: int,
              augment: bool = True) -> dict:
    """Train a model on crops for ``budget_s`` wall seconds (whole steps; the last step may
    end a little after it), epoch after epoch in a seeded order, as the trainer steps."""
    import torch
    import torch.nn.functional as F

    from twin.perception.network_input import to_input
    from twin.train import transforms

    model.train()
    optimizer = torch.optim.Adam([p for p in model.parameters() if p.requires_grad], lr=lr)
    g = torch.Generator().manual_seed(seed)
    torch.manual_seed(seed)
    seen = steps = correct = 0
    loss_sum = 0.0
    n = len(arrays)
    start = time.perf_counter()
    elapsed = 0.0
    while elapsed < budget_s:
        order = torch.randperm(n, generator=g).numpy()
        for i in range(0, n, batch_size):
            idx = order[i:i + batch_size]
            if len(idx) < 2 and n > 1:  # a batch of one upsets batch norm
                continue
            batch = torch.from_numpy(arrays.x[idx])
            if augment:
                batch = transforms.augment(batch, g, transforms.TABLE_B1)
            x = to_input(batch)
            y = torch.from_numpy(arrays.y[idx])
            logits = model(x)
            loss = F.cross_entropy(logits, y)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            seen += len(idx)
            steps += 1
            loss_sum += float(loss.detach()) * len(idx)
            correct += int((logits.argmax(1) == y).sum())
            elapsed = time.perf_counter() - start
            if elapsed >= budget_s:
                break
    return {"train_seconds": round(elapsed, 2), "crops_seen": seen, "steps": steps,
            "epochs_done": round(seen / n, 2) if n else 0.0,
            "train_crops_per_s": seen / elapsed if elapsed else float("nan"),
            "train_loss": loss_sum / seen if seen else float("nan"),
            "train_accuracy": correct / seen if seen else float("nan")}


def infer(network, arrays, batch_size: int, threads: int) -> tuple[float, object, float]:
    """Run the inference network over prepared crops with ``threads`` torch threads.

    One batch is run first, untimed (oneDNN picks its kernels then). Returns (crops/s,
    predicted classes, seconds)."""
    import numpy as np
    import torch

    from twin.perception.network_input import to_input

    before = torch.get_num_threads()
    torch.set_num_threads(threads)
    try:
        with torch.inference_mode():
            def run(lo: int, hi: int):
                x = to_input(arrays.x[lo:hi]).contiguous(memory_format=torch.channels_last)
                return network(x).argmax(1).numpy()

            run(0, min(len(arrays), batch_size))
            t0 = time.perf_counter()
            pred = [run(i, i + batch_size) for i in range(0, len(arrays), batch_size)]
            seconds = time.perf_counter() - t0
    finally:
        torch.set_num_threads(before)
    pred = np.concatenate(pred) if pred else np.zeros(0, np.int64)
    return len(arrays) / seconds if seconds else float("nan"), pred, seconds


def run_cell(task_name: str, arch: str, hw: tuple[int, int], train, val, args) -> dict:
    """Train one architecture at one input size for the budget and measure it."""
    import torch

    from twin.perception.networks import inference_network
    from twin.train import models

    task = TASKS[task_name]
    torch.manual_seed(args.seed)
    model = models.build_model(arch, len(task.classes))
    row = {"arch": arch, "input_hw": list(hw), "params": models.count_parameters(model)}
    row.update(train_for(model, train, args.budget_s, args.batch_size, args.lr, args.seed,
                         augment=not args.no_augment))
    model.eval()
    network = inference_network(model)
    for t in args.threads:
        rate, pred, seconds = infer(network, val, args.infer_batch, t)
        row[f"infer_crops_per_s_{t}t"] = rate
        row[f"infer_seconds_{t}t"] = round(seconds, 2)
        if "val_accuracy" not in row:
            row["val_accuracy"] = float((pred == val.y).mean()) if len(val) else float("nan")
            row["val_crops"] = len(val)
    return row


def main(argv: list[str] | None = None) -> int:
    """Run the grid, print the table and write the JSON; 2 on a bad command line."""
    try:
        args = parse_args(argv)
        cells = [(arch, cell_input_hw(args.task, arch, size))
                 for arch in args.archs for size in args.sizes]
    except UsageError as exc:
        print(f"architectures.py: error: {exc}", file=sys.stderr)
        return 2
    import torch

    from twin.machine import commit, machine_info

    if args.train_threads is not None:
        torch.set_num_threads(args.train_threads)
    train_threads = torch.get_num_threads()
    command = sys.argv if argv is None else ["architectures.py", *argv]
    sizes = sorted({hw for _, hw in cells})
    start = time.perf_counter()
    head = commit()  # the checkout the cells run
    print(f"cutting crops: train {args.max_train} and val {args.max_val} images, sizes "
          f"{', '.join(f'{h}x{w}' for h, w in sizes)}", flush=True)
    train, train_facts = cut_crops(args.data, "train", args.task, args.max_train, sizes)
    val, val_facts = cut_crops(args.data, "val", args.task, args.max_val, sizes)
    print(f"  {train_facts['crops']} training crops from {train_facts['images']} images, "
          f"{val_facts['crops']} validation crops from {val_facts['images']} images "
          f"({train_facts['seconds'] + val_facts['seconds']:.0f} s)", flush=True)
    settings = {"task": args.task, "data": str(Path(args.data).resolve()),
                "archs": args.archs, "scales": args.scales, "budget_s": args.budget_s,
                "max_train": args.max_train, "max_val": args.max_val,
                "batch_size": args.batch_size, "infer_batch": args.infer_batch, "lr": args.lr,
                "optimizer": "Adam, constant lr", "augment": not args.no_augment,
                "seed": args.seed, "train_threads": train_threads,
                "infer_threads": args.threads, "pretrained": None,
                "train": train_facts, "val": val_facts}
    rows = []
    for k, (arch, hw) in enumerate(cells, 1):
        torch.set_num_threads(train_threads)
        row = run_cell(args.task, arch, tuple(hw), train[hw], val[hw], args)
        rows.append(row)
        print(f"[{k}/{len(cells)}] {arch} {hw[0]}x{hw[1]}: {row['crops_seen']} crops in "
              f"{row['train_seconds']:.0f} s ({row['train_crops_per_s']:.1f}/s), val accuracy "
              f"{row['val_accuracy']:.2%}", flush=True)
    wall = time.perf_counter() - start
    results = {"machine": machine_info(), "commit": head, "command": command,
               "torch": torch.__version__,
               "settings": settings, "wall_s": round(wall, 1), "rows": rows}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print()
    print(format_table(rows, args.threads))
    print(f"\n{len(rows)} cells in {wall:.0f} s (train threads {train_threads}); wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
