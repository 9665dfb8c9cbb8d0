"""The paper's Table 2 on the simulated real set: fine-tuning by key squares, training set and
epoch budget, scored on the split's test set, on S and on G.

For each key-square grid (3x3, 4x4), training set (d, d+r, d+rr) and epoch budget (paper:
500+500, 1000+500, 1000+1000 epochs of head + all), the piece classifier trained on synthetic
data (``--base``) is fine-tuned with :func:`twin.train.finetune.finetune` on the piece-square
set rendered by ``twin datagen piece-square`` (a domain the synthetic set does not cover), and
its best checkpoint is scored. On a CPU the budgets are cut to a fiftieth (``--budgets``,
default 10+10, 20+10, 20+20) and the JSON says so. Runs already finished in ``--work`` are read, not redone.

Writes ``benchmarks/results/table2.json`` and ``benchmarks/results/table2.md``.

Run:
  python benchmarks/table2.py --data PIECE_SQUARE_DIR --game GAME_DIR --base CHECKPOINT \
      --work /tmp/table2 [--budgets 10+10,20+10,20+20]
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import twin  # noqa: F401  (sets MUJOCO_GL)

PAPER_BUDGETS = ("500+500", "1000+500", "1000+1000")
#: The paper's best results (SPEC, "The real piece-square set"): 4x4 key squares.
PAPER_BEST = {"S": 0.9886, "G": 1.0000}
RESULTS = Path(__file__).resolve().parent / "results"


def _acc(r: dict | None) -> float | None:
    return None if not r else round(r["accuracy"], 4)


def main(argv=None) -> int:
    import torch

    from twin.machine import machine_info
    from twin.train.finetune import finetune
    from twin.train.trainer import parse_epochs

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--data", required=True, help="piece-square photo folder")
    p.add_argument("--game", default=None, help="game set folder (G)")
    p.add_argument("--base", required=True, help="piece checkpoint trained on synthetic data")
    p.add_argument("--work", required=True, help="folder for the fine-tuning runs")
    p.add_argument("--budgets", default=None,
                   help="comma-separated HEAD+ALL budgets (default: the paper's on a GPU, "
                   "a fiftieth of them, 10+10,20+10,20+20, on a CPU)")
    p.add_argument("--key-squares", default="3x3,4x4")
    p.add_argument("--train-sets", default="d,d+r,d+rr")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=str(RESULTS / "table2.json"))
    args = p.parse_args(argv)
    gpu = torch.cuda.is_available()
    budgets = args.budgets.split(",") if args.budgets else (
        list(PAPER_BUDGETS) if gpu else ["10+10", "20+10", "20+20"])
    rows = []
    t_start = time.perf_counter()
    for keys in args.key_squares.split(","):
        for train_set in args.train_sets.split(","):
            for budget in budgets:
                run = Path(args.work) / f"{keys}_{train_set}_{budget}"
                done = run / "results.json"
                if done.is_file():
                    r = json.loads(done.read_text())
                else:
                    print(f"fine-tuning: {keys} key squares, set {train_set}, epochs {budget}",
                          flush=True)
                    r = finetune(args.data, args.base, run, key_squares=keys, train_set=train_set,
                                 epochs=parse_epochs(budget), game=args.game, seed=args.seed,
                                 resume=(run / "state.pt").exists(), progress=False)
                rows.append({"key_squares": keys, "train_set": train_set, "epochs": budget,
                             "train_crops": r["sizes"]["train"], "test_crops": r["sizes"]["test"],
                             "test_before": _acc(r.get("test_before")), "test": _acc(r["test"]),
                             "S": _acc(r["S"]), "G": _acc(r.get("G")),
                             "best_epoch": r["best_epoch"],
                             "seconds_training": r["seconds_training"]})
                print(f"  {keys} {train_set} {budget}: test {rows[-1]['test']} S {rows[-1]['S']} "
                      f"G {rows[-1]['G']}", flush=True)
    base_meta = json.loads((Path(args.base) / "model.json").read_text())
    out = {
        "rows": rows,
        "budgets": budgets,
        "budgets_note": ("the paper's epoch budgets" if budgets == list(PAPER_BUDGETS) else
                         f"reduced from the paper's {', '.join(PAPER_BUDGETS)} to fit this "
                         f"{'GPU' if gpu else 'CPU'}"),
        "base": {"checkpoint": str(args.base), "arch": base_meta["arch"],
                 "input_hw": base_meta["input_hw"]},
        "data": {"piece_square": str(args.data), "game": args.game},
        "paper_best": PAPER_BEST,
        "seconds": round(time.perf_counter() - t_start, 1),
        "machine": {**machine_info(), "torch": torch.__version__,
                    "cuda": torch.cuda.get_device_name(0) if gpu else None},
    }
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    fmt = lambda v: "-" if v is None else f"{v:.4f}"  # noqa: E731
    lines = [
        "# Table 2 on the simulated real set",
        "",
        f"Base: {base_meta['arch']} piece classifier trained on synthetic data "
        f"(input {base_meta['input_hw'][0]}x{base_meta['input_hw'][1]}). Epochs: "
        f"{out['budgets_note']}. Accuracy of the best checkpoint (on validation) on the split's "
        "test set, on S (quarter-square shifted crops of D) and on G (unique piece-square pairs "
        "of two Adams games). 'before' is the base model on the same test set.",
        "",
        "| key squares | training set | epochs | train crops | before | test | S | G |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(f"| {r['key_squares']} | {r['train_set']} | {r['epochs']} | {r['train_crops']} "
                     f"| {fmt(r['test_before'])} | {fmt(r['test'])} | {fmt(r['S'])} | {fmt(r['G'])} |")
    lines += ["", f"Paper (real photos, 4x4 key squares, best of its Table 2): S {PAPER_BEST['S']:.4f}, "
              f"G {PAPER_BEST['G']:.4f}.", ""]
    path.with_suffix(".md").write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
