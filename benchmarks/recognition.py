"""Benchmark of recognition: per-square accuracy, boards without error, seconds per board.

Reads trained classifiers (``twin train`` outputs, or trains them first with ``--train``), then
recognizes every image of a synthetic data set's test split as the robot would: crops cut with
:mod:`twin.perception.crops` from the image and its board geometry (the labelled corners of the
data set, i.e. the true board pose projected through the true camera), occupancy on 64 squares
and pieces on the occupied ones, each in one batch. Reports

* per-square accuracy and boards without error (targets 99.8 % and 95 %; chesscog: 99.77 % and
  93.86 % on its synthetic test set), with the errors broken down by kind;
* seconds per board for recognition (crops + both classifiers; decoding the image file is not
  counted), mean and 95th percentile (target: under 0.5 s on this CPU with the fast models);
* the architectures, their input sizes, their training time and settings, and the machine.

Writes ``benchmarks/results/recognition.json``; with ``--label`` several model sets (the fast
models, a shortened CPU run of the paper's) go side by side into the same file.

Run:
  python benchmarks/recognition.py --data DATASET --models DIR --label fast
  python benchmarks/recognition.py --data DATASET --models DIR --train --arch small_cnn \
      --epochs-occupancy 0+3 --epochs-piece 0+4 --label fast
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import twin  # noqa: F401  (sets MUJOCO_GL)

TARGET_SQUARE = 0.998
TARGET_BOARD = 0.95
TARGET_SECONDS = 0.5
#: A piece is "hidden" below this visible share (the labels' per-square visibility): in the
#: twin's hand-camera images the gripper finger covers part of the h-file, and tall pieces hide
#: short ones; no classifier can see those. Figures are given with and without them.
VISIBLE_MIN = 0.25
DEFAULT_OUT = Path(__file__).resolve().parent / "results" / "recognition.json"


def machine_info() -> dict:
    """Return the machine (:func:`twin.machine.machine_info`) and torch's facts."""
    import torch

    from twin.machine import machine_info as machine

    return {**machine(), "torch": torch.__version__, "torch_threads": torch.get_num_threads(),
            "cuda": torch.cuda.get_device_name(0) if torch.cuda.is_available() else None}


def train_models(args) -> None:
    """Train both classifiers into ``args.models`` (each resumable on its own)."""
    from twin.train.trainer import TrainConfig, parse_epochs, train_on_dataset

    for task, arch, epochs, max_train in (
            ("occupancy", args.arch_occupancy or args.arch, args.epochs_occupancy,
             args.max_train_occupancy),
            ("piece", args.arch_piece or args.arch, args.epochs_piece, args.max_train_piece)):
        out = Path(args.models) / task
        if (out / "summary.json").is_file():
            print(f"{task}: already trained in {out}")
            continue
        head, all_ = parse_epochs(epochs)
        cfg = TrainConfig(task=task, arch=arch, epochs_head=head, epochs_all=all_,
                          lr_head=1e-3, lr_all=args.lr, amp=args.amp, seed=args.seed,
                          notes={"data": str(args.data), "max_train": max_train,
                                 "max_val": args.max_val})
        train_on_dataset(cfg, out, resume=(out / "state.pt").exists())


def _training_record(run: Path) -> dict:
    summary = json.loads((run / "summary.json").read_text()) if (run / "summary.json").is_file() else {}
    config = json.loads((run / "config.json").read_text()) if (run / "config.json").is_file() else {}
    hist = summary.get("history", [])
    return {"arch": config.get("arch"), "input_hw": summary.get("input_hw"),
            "epochs": [config.get("epochs_head"), config.get("epochs_all")],
            "lr": [config.get("lr_head"), config.get("lr_all")], "amp": config.get("amp"),
            "train_images": config.get("notes", {}).get("max_train"),
            "train_crops_per_epoch": hist[0]["train_crops"] if hist else None,
            "training_seconds": summary.get("seconds_training"),
            "val_accuracy_best": (summary.get("best") or {}).get("val_accuracy"),
            "device": summary.get("device")}


def evaluate(args) -> dict:
    """Recognize the test split; return the figures."""
    import chess

    from twin.datagen.reader import SyntheticDataset
    from twin.perception.recognize import Recognizer, find_checkpoint

    rec = Recognizer(args.models, device=args.device)
    squares = correct = boards = clean = 0
    seen_squares = seen_correct = seen_clean = hidden = 0
    errors = {"empty_as_occupied": 0, "occupied_as_empty": 0, "wrong_piece": 0}
    times, outcomes = [], {"ok": 0, "retry": 0, "halt": 0}
    with SyntheticDataset(args.data, split="test") as ds:
        n = len(ds) if args.max_test is None else min(len(ds), args.max_test)
        for i in range(n):
            sample = ds[i]
            image, geometry = sample.image(), sample.geometry()
            t0 = time.perf_counter()
            reading = rec.read(image, geometry, turn=sample.white_to_move)
            times.append(time.perf_counter() - t0)
            truth = chess.Board(sample.fen)
            got = reading.recognition.board()
            visibility = np.asarray(sample.row["visibility"], float)
            wrong = wrong_seen = 0
            for sq in chess.SQUARES:
                a, b = truth.piece_at(sq), got.piece_at(sq)
                is_hidden = a is not None and not visibility[sq] >= VISIBLE_MIN
                hidden += is_hidden
                seen_squares += not is_hidden
                if a == b:
                    seen_correct += not is_hidden
                    continue
                wrong += 1
                wrong_seen += not is_hidden
                if a is None:
                    errors["empty_as_occupied"] += 1
                elif b is None:
                    errors["occupied_as_empty"] += 1
                else:
                    errors["wrong_piece"] += 1
            squares += 64
            correct += 64 - wrong
            boards += 1
            clean += wrong == 0
            seen_clean += wrong_seen == 0
            outcomes[reading.outcome] += 1
            if (i + 1) % 50 == 0:
                print(f"  {i + 1}/{n} boards: {correct / squares:.4%} squares, "
                      f"{clean / boards:.2%} boards", flush=True)
    t = np.array(times[1:] if len(times) > 1 else times)  # the first includes warm-up
    return {
        "test_boards": boards, "test_squares": squares,
        "per_square_accuracy": correct / squares, "boards_without_error": clean / boards,
        "square_errors": errors, "legality_outcomes": outcomes,
        "without_hidden_pieces": {
            "visible_min": VISIBLE_MIN, "hidden_pieces": hidden,
            "per_square_accuracy": seen_correct / max(1, seen_squares),
            "boards_without_error": seen_clean / max(1, boards)},
        "seconds_per_board": {"mean": float(t.mean()), "p95": float(np.percentile(t, 95)),
                              "max": float(t.max())},
        "models": {task: {**_training_record(Path(args.models) / task),
                          "checkpoint": str(find_checkpoint(args.models, task))}
                   for task in ("occupancy", "piece")},
        "geometry": "labelled corners (true board pose through the true camera)",
    }


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", required=True, help="synthetic data set (its test split is used)")
    p.add_argument("--models", required=True, help="folder with occupancy/ and piece/ runs")
    p.add_argument("--label", default="fast", help="name of this model set in the JSON")
    p.add_argument("--note", default="", help="a note stored with the figures")
    p.add_argument("--train", action="store_true", help="train the models first (resumable)")
    p.add_argument("--arch", default="small_cnn")
    p.add_argument("--arch-occupancy", default=None)
    p.add_argument("--arch-piece", default=None)
    p.add_argument("--epochs-occupancy", default="0+3")
    p.add_argument("--epochs-piece", default="0+4")
    p.add_argument("--max-train-occupancy", type=int, default=None)
    p.add_argument("--max-train-piece", type=int, default=None)
    p.add_argument("--max-val", type=int, default=100)
    p.add_argument("--lr", type=float, default=1e-3, help="learning rate from scratch")
    p.add_argument("--amp", action="store_true")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--max-test", type=int, default=None, help="only the first N test boards")
    p.add_argument("--device", default="auto")
    p.add_argument("--out", default=str(DEFAULT_OUT))
    args = p.parse_args(argv)
    if args.train:
        train_models(args)
    figures = evaluate(args)
    figures["note"] = args.note
    figures["targets"] = {"per_square_accuracy_min": TARGET_SQUARE,
                          "boards_without_error_min": TARGET_BOARD,
                          "seconds_per_board_max": TARGET_SECONDS,
                          "met": {"per_square": figures["per_square_accuracy"] >= TARGET_SQUARE,
                                  "boards": figures["boards_without_error"] >= TARGET_BOARD,
                                  "seconds": figures["seconds_per_board"]["mean"] <= TARGET_SECONDS}}
    figures["machine"] = machine_info()
    with open(Path(args.data) / "manifest.json") as f:
        manifest = json.load(f)
    splits = [p[1] for p in manifest.get("positions", [])]
    figures["data"] = {"folder": str(args.data), "config": manifest.get("config"),
                       "split_counts": {s: splits.count(s) for s in ("train", "val", "test")}}
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    existing = json.loads(out.read_text()) if out.is_file() else {}
    existing[args.label] = figures
    existing["chesscog"] = {"per_square_accuracy": 0.9977, "boards_without_error": 0.9386,
                            "seconds_per_board_cpu": 2.1, "seconds_per_board_gpu": 0.35}
    out.write_text(json.dumps(existing, indent=2))
    f = figures
    print(f"{args.label}: per square {f['per_square_accuracy']:.4%} (target {TARGET_SQUARE:.1%}), "
          f"boards without error {f['boards_without_error']:.2%} (target {TARGET_BOARD:.0%}), "
          f"{f['seconds_per_board']['mean']:.3f} s per board (target < {TARGET_SECONDS} s); "
          f"without the {f['without_hidden_pieces']['hidden_pieces']} hidden pieces: "
          f"{f['without_hidden_pieces']['per_square_accuracy']:.4%} per square, "
          f"{f['without_hidden_pieces']['boards_without_error']:.2%} boards; "
          f"{f['test_boards']} test boards -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
