"""Benchmark of recognition: per-square accuracy, boards without error, seconds per board.

Reads trained classifiers (``twin train`` outputs, or trains them first with ``--train``), then
recognizes every image of a synthetic data set's test split as the robot would: crops cut with
:mod:`twin.perception.crops` from the image and its board geometry (the labelled corners of the
data set, i.e. the true board pose projected through the true camera), occupancy on 64 squares
and pieces on the occupied ones, each in one batch. Every board is read with each decoder of
:mod:`twin.perception.decode`: ``argmax`` (each square on its own, chesscog's way) and ``valid``
(the most probable placement with one king a side and reachable material; the piece classifier
then sees the squares above the decoder's occupancy screen, and the others only when they could
change the placement). Reports, per decoder,

* per-square accuracy and boards without error (targets 99.8 % and 95 %; chesscog: 99.77 % and
  93.86 % on its synthetic test set), with the errors broken down by kind;
* seconds per board for recognition (crops + both classifiers + decoding and the legality check;
  decoding the image file is not counted), mean and 95th percentile (target, issue #17: at most
  0.2 s on this two-core CPU with the fast models), and how many squares the piece classifier
  saw;
* the same without the hidden pieces (less than a quarter visible), and where those stand;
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
import os
import sys
from pathlib import Path

import numpy as np

import twin  # noqa: F401  (sets MUJOCO_GL)

TARGET_SQUARE = 0.998
TARGET_BOARD = 0.95
#: Seconds per board, mean over the test boards, with either decoder (issue #17; was 0.5 s).
TARGET_SECONDS = 0.2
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


class _Score:
    """Per-square and per-board tallies of one decoder over the test boards."""

    def __init__(self):
        self.squares = self.correct = self.boards = self.clean = 0
        self.seen_squares = self.seen_correct = self.seen_clean = 0
        self.errors = {"empty_as_occupied": 0, "occupied_as_empty": 0, "wrong_piece": 0}
        self.outcomes = {"ok": 0, "retry": 0, "halt": 0}
        self.times: list[float] = []
        self.cpu_times: list[float] = []
        self.piece_squares: list[int] = []

    def add(self, truth, reading, hidden: np.ndarray, seconds: float, cpu_seconds: float) -> None:
        import chess

        got = reading.recognition.board()
        wrong = wrong_seen = 0
        for sq in chess.SQUARES:
            a, b = truth.piece_at(sq), got.piece_at(sq)
            self.seen_squares += not hidden[sq]
            if a == b:
                self.seen_correct += not hidden[sq]
                continue
            wrong += 1
            wrong_seen += not hidden[sq]
            kind = ("empty_as_occupied" if a is None else "occupied_as_empty" if b is None
                    else "wrong_piece")
            self.errors[kind] += 1
        self.squares += 64
        self.correct += 64 - wrong
        self.boards += 1
        self.clean += wrong == 0
        self.seen_clean += wrong_seen == 0
        self.outcomes[reading.outcome] += 1
        self.times.append(seconds)
        self.cpu_times.append(cpu_seconds)
        if reading.classified is not None:
            self.piece_squares.append(int(np.count_nonzero(reading.classified)))

    def figures(self) -> dict:
        t = np.array(self.times[1:] if len(self.times) > 1 else self.times)  # first: warm-up
        cpu = np.array(self.cpu_times[1:] if len(self.cpu_times) > 1 else self.cpu_times)
        per_square, boards = self.correct / self.squares, self.clean / self.boards
        return {
            "per_square_accuracy": per_square, "boards_without_error": boards,
            "square_errors": self.errors, "legality_outcomes": self.outcomes,
            "without_hidden_pieces": {
                "per_square_accuracy": self.seen_correct / max(1, self.seen_squares),
                "boards_without_error": self.seen_clean / max(1, self.boards)},
            "seconds_per_board": {"mean": float(t.mean()), "p95": float(np.percentile(t, 95)),
                                  "max": float(t.max())},
            # CPU time of this process (all its threads): on a machine that others load, with
            # one thread, close to what the board takes on an idle one.
            "cpu_seconds_per_board": {"mean": float(cpu.mean()),
                                      "p95": float(np.percentile(cpu, 95))},
            "piece_squares_per_board": {
                "mean": float(np.mean(self.piece_squares)) if self.piece_squares else None,
                "boards_with_all_64": int(sum(n == 64 for n in self.piece_squares))},
            "targets_met": {"per_square": per_square >= TARGET_SQUARE,
                            "boards": boards >= TARGET_BOARD,
                            "seconds": float(t.mean()) <= TARGET_SECONDS},
        }


def evaluate(args) -> dict:
    """Recognize the test split with each decoder; return the figures."""
    import chess

    from twin.perception.decode import DECODERS
    from twin.perception.recognize import find_checkpoint
    from twin.train.board_eval import read_boards

    scores = {name: _Score() for name in DECODERS}
    hidden_total, hidden_by_file = 0, [0] * 8
    n = 0
    for i, n, sample, truth, readings in read_boards(args.models, args.data, split="test",
                                                     max_boards=args.max_test,
                                                     decoders=DECODERS, device=args.device):
        visibility = np.asarray(sample.row["visibility"], float)
        hidden = np.array([truth.piece_at(sq) is not None and not visibility[sq] >= VISIBLE_MIN
                           for sq in chess.SQUARES])
        hidden_total += int(hidden.sum())
        for sq in np.flatnonzero(hidden):
            hidden_by_file[chess.square_file(int(sq))] += 1
        for name, (reading, seconds, cpu_seconds) in readings.items():
            scores[name].add(truth, reading, hidden, seconds, cpu_seconds)
        if (i + 1) % 50 == 0:
            print(f"  {i + 1}/{n} boards: " + "; ".join(
                f"{name} {s.correct / s.squares:.4%} squares, {s.clean / s.boards:.2%} boards"
                for name, s in scores.items()), flush=True)
    return {
        "test_boards": n, "test_squares": 64 * n,
        "decoders": {name: s.figures() for name, s in scores.items()},
        "hidden_pieces": {"visible_min": VISIBLE_MIN, "count": hidden_total,
                          "by_file": dict(zip("abcdefgh", hidden_by_file))},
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
    p.add_argument("--threads", type=int, default=None,
                   help="torch threads for recognition (default: torch's, one per core)")
    p.add_argument("--out", default=str(DEFAULT_OUT))
    args = p.parse_args(argv)
    if args.train:
        train_models(args)
    if args.threads is not None:
        import torch

        torch.set_num_threads(args.threads)
    load_before = round(os.getloadavg()[0], 2)
    figures = evaluate(args)
    figures["load_average_1m_before"] = load_before  # the machine's own "load_average_1m" is after
    figures["note"] = args.note
    figures["targets"] = {"per_square_accuracy_min": TARGET_SQUARE,
                          "boards_without_error_min": TARGET_BOARD,
                          "seconds_per_board_max": TARGET_SECONDS}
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
    for name, f in figures["decoders"].items():
        print(f"{args.label}, {name}: per square {f['per_square_accuracy']:.4%} (target "
              f"{TARGET_SQUARE:.1%}), boards without error {f['boards_without_error']:.2%} "
              f"(target {TARGET_BOARD:.0%}), {f['seconds_per_board']['mean']:.3f} s per board "
              f"(p95 {f['seconds_per_board']['p95']:.3f} s; target <= {TARGET_SECONDS} s); "
              f"without the {figures['hidden_pieces']['count']} hidden pieces: "
              f"{f['without_hidden_pieces']['per_square_accuracy']:.4%} per square, "
              f"{f['without_hidden_pieces']['boards_without_error']:.2%} boards")
    print(f"{figures['test_boards']} test boards -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
