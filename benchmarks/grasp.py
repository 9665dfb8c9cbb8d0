"""The grasp benchmark's full protocol in physics: the paper's Table 3 reproduced, and beyond.

The paper's protocol (2 pieces x 4 squares x 9 positions x 10 trials = 720 grasps) with the
fitted error model (twin/config.py, benchmarks/grasp_fit.py), in three configurations: the
paper's (with its compensation), without the compensation, and with the compensation and
``--recentre`` (the look at the piece and the hand-eye check on the gripper, which replaces the
compensation; the look alone, ``--no-hand-eye-check``, runs at the ablation's size as
``recentre_look_only``); then the ablation: each
error source set to zero (with compensation, no re-centring) at ``--ablation-trials`` trials per
condition (default 1: 72 trials a source, a trial-level figure). Every configuration is
exactly a ``twin grasp-bench`` run (the same trial code, the same seed, the same files: each
folder under ``--work`` resumes with ``twin grasp-bench --resume``); one condition's scene and
hover capture serve all configurations.

Writes ``benchmarks/results/grasp.json`` (``pawn_edge_success``, ``king_edge_success``: the
fraction of edge conditions accurate or remedied, the paper's protocol with its compensation;
``recentre_edge_success``: the trial success of both pieces' edge shifts with ``--recentre``;
each configuration's table, failures and seconds of wall time per trial) and ``grasp.md`` (the
tables), and copies the paper-protocol chart and heat map to ``docs/images/``.

Run: ``python benchmarks/grasp.py [--workers 2] [--work DIR]`` (about an hour on two cores;
resumable: run it again with the same ``--work``).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import shutil
import time
from dataclasses import replace
from pathlib import Path

import twin  # noqa: F401  (sets MUJOCO_GL before MuJoCo is imported)
from twin import config
from twin.closedloop.bench import (SETTINGS_FILE, TRIALS_FILE, BenchSettings, keep_finished,
                                   read_trials, summarise)
from twin.closedloop.error_model import SOURCES, ErrorModel
from twin.closedloop.report import markdown_table, write_report
from twin.files import write_atomic, write_json_atomic
from twin.machine import commit, machine_info

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
IMAGES = ROOT / "docs" / "images"


def configurations(ablation_trials: int) -> dict[str, BenchSettings]:
    """Return the benchmark's configurations by name."""
    paper = BenchSettings()
    none = (0.0, 0.0)
    configs = {
        "compensated": paper,
        "uncompensated": replace(paper, compensation=none),
        "recentre_compensated": replace(paper, recentre=True),
        # the look at the piece alone, without the hand-eye check on the gripper (the earlier
        # --recentre), at the ablation's size: its trials are those of recentre_compensated
        "recentre_look_only": replace(paper, recentre=True, hand_eye_check=False,
                                      trials=ablation_trials),
    }
    for source in SOURCES:
        configs[f"without_{source}"] = replace(paper, trials=ablation_trials,
                                               error_model=ErrorModel().without(source))
    return configs


def _run(args: tuple) -> tuple[str, dict[str, list[dict]]]:
    condition, todo = args
    from twin.closedloop.trial import GraspRig

    rig = GraspRig(condition)
    out: dict[str, list[dict]] = {}
    try:
        for name, s in todo.items():
            out[name] = [{"key": condition.key,
                          **rig.run(i, s.seed, s.error_model, belief=s.belief,
                                    compensation=s.compensation, recentre=s.recentre,
                                    hand_eye_check=s.hand_eye_check).to_dict()}
                         for i in range(s.trials)]
    finally:
        rig.close()
    return condition.key, out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--work", default="grasp-bench-runs")
    parser.add_argument("--ablation-trials", type=int, default=1)
    parser.add_argument("--only", default=None, help="comma-separated configuration names")
    args = parser.parse_args(argv)
    head = commit()  # the checkout the trials run, not the one the results are written at
    configs = configurations(args.ablation_trials)
    if args.only:
        configs = {k: v for k, v in configs.items() if k in args.only.split(",")}
    work = Path(args.work)
    done: dict[str, set[str]] = {}
    for name, settings in configs.items():
        folder = work / name
        folder.mkdir(parents=True, exist_ok=True)
        write_json_atomic(folder / SETTINGS_FILE, settings.to_dict())
        done[name] = keep_finished(folder / TRIALS_FILE, settings.trials)
    conditions = BenchSettings().conditions()
    tasks = []
    for c in conditions:
        todo = {n: s for n, s in configs.items() if c.key not in done[n]}
        if todo:
            tasks.append((c, todo))
    total = sum(len(t[1]) for t in tasks)
    print(f"{len(conditions)} conditions, {total} condition-configurations to run", flush=True)
    start = time.perf_counter()
    handles = {n: open(work / n / TRIALS_FILE, "a") for n in configs}
    finished = 0
    try:
        with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
            for key, out in pool.imap_unordered(_run, tasks):
                for name, trials in out.items():
                    fh = handles[name]
                    fh.writelines(json.dumps(t) + "\n" for t in trials)
                    fh.flush()
                    os.fsync(fh.fileno())
                finished += 1
                print(f"[{finished}/{len(tasks)}] {key} "
                      f"{time.perf_counter() - start:.0f} s", flush=True)
    finally:
        for fh in handles.values():
            fh.close()
    summaries = {}
    for name, settings in configs.items():
        trials = read_trials(work / name / TRIALS_FILE)
        summary = summarise(trials, settings)
        write_json_atomic(work / name / "summary.json", summary)
        write_report(summary, work / name)
        summaries[name] = summary
    write_results(summaries, work, head)
    return 0


def _edge(summary: dict, piece: str) -> float | None:
    cell = summary["table"].get(piece, {}).get("edge")
    return None if cell is None else cell["success"]


def _edge_trials(summary: dict, pieces=("pawn", "king")) -> float | None:
    rows = [t for t in summary["trials"] if t["shift"] == "edge" and t["piece"] in pieces]
    return sum(t["correct"] for t in rows) / len(rows) if rows else None


def _spread(summary: dict) -> dict:
    """Each Table 3 column of a run against the paper's binomial spread (Jeffreys 95 %)."""
    from twin.closedloop.fit import FIT_COLUMNS, paper_interval

    columns = {}
    for piece, cells in summary["table"].items():
        for column in FIT_COLUMNS:
            if piece not in config.PAPER_TABLE3 or column not in cells:
                continue
            lo, hi = paper_interval(piece, column)
            value = cells[column]["success"]
            columns[f"{piece}_{column}"] = {"twin": value,
                                            "paper": config.PAPER_TABLE3[piece][column],
                                            "interval": [round(lo, 3), round(hi, 3)],
                                            "within": lo <= value <= hi}
    return {"columns": columns, "within": sum(c["within"] for c in columns.values()),
            "of": len(columns)}


def _ablation(summaries: dict[str, dict]) -> dict:
    """Each source set to zero against the paper configuration on the very same trials.

    The ablation runs trial 0 .. n-1 of every condition; a trial's draws depend only on the
    seed, the condition and its index, so those trials of the paper configuration are the same
    draws with the source present: the difference is what the source costs.
    """
    paper = summaries.get("compensated")
    out = {}
    for name, s in summaries.items():
        if not name.startswith("without_") or paper is None:
            continue
        n = s["settings"]["trials"]
        base = [t for t in paper["trials"] if t["trial"] < n]
        rate = s["trial_rate"]
        base_rate = sum(t["correct"] for t in base) / len(base) if base else None
        edge = [t for t in s["trials"] if t["shift"] == "edge"]
        base_edge = [t for t in base if t["shift"] == "edge"]
        out[name.removeprefix("without_")] = {
            "trials": len(s["trials"]), "trial_rate": rate,
            "trial_rate_with_the_source": base_rate,
            "cost": None if base_rate is None else rate - base_rate,
            "edge_trial_rate": sum(t["correct"] for t in edge) / len(edge) if edge else None,
            "edge_trial_rate_with_the_source": (sum(t["correct"] for t in base_edge)
                                                / len(base_edge)) if base_edge else None}
    return out


def _look_only(summaries: dict[str, dict]) -> dict | None:
    """The look without the hand-eye check against the full --recentre on the same trials."""
    only, full = summaries.get("recentre_look_only"), summaries.get("recentre_compensated")
    if only is None or full is None:
        return None
    n = only["settings"]["trials"]
    same = [t for t in full["trials"] if t["trial"] < n]

    def rate(rows, edge=False):
        rows = [t for t in rows if not edge or t["shift"] == "edge"]
        return sum(t["correct"] for t in rows) / len(rows) if rows else None

    return {"trials": len(only["trials"]), "trial_rate": rate(only["trials"]),
            "edge_trial_rate": rate(only["trials"], True),
            "with_hand_eye_check_trial_rate": rate(same),
            "with_hand_eye_check_edge_trial_rate": rate(same, True),
            "failures": only["failures"]}


def write_results(summaries: dict[str, dict], work: Path, head: str | None = None) -> None:
    paper = summaries.get("compensated")
    recentre = summaries.get("recentre_compensated")
    result = {
        "benchmark": "grasp", "machine": machine_info(), "commit": head,
        "protocol": "2 pieces x 4 squares x 9 positions x 10 trials = 720 grasps per configuration",
        "error_model": ErrorModel().to_dict(),
        "compensation_mm": [v * 1e3 for v in config.SYSTEM_ERROR_COMPENSATION],
        "pawn_edge_success": _edge(paper, "pawn") if paper else None,
        "king_edge_success": _edge(paper, "king") if paper else None,
        "pawn_edge_trial_success": _edge_trials(paper, ("pawn",)) if paper else None,
        "king_edge_trial_success": _edge_trials(paper, ("king",)) if paper else None,
        "recentre_edge_success": _edge_trials(recentre) if recentre else None,
        "recentre_edge_success_by_piece": {
            p: _edge_trials(recentre, (p,)) for p in ("pawn", "king")} if recentre else None,
        "recentre_seconds_per_grasp": recentre["look_s_per_trial"] if recentre else None,
        "recentre_look_only": _look_only(summaries),
        "paper_spread": _spread(paper) if paper else None,
        "ablation": _ablation(summaries),
        "configurations": {
            name: {"trials": len(s["trials"]), "trial_rate": s["trial_rate"],
                   "table": s["table"], "failures": s["failures"],
                   "wall_s_per_trial": s["wall_s_per_trial"],
                   "look_s_per_trial": s["look_s_per_trial"],
                   "settings": {k: s["settings"][k] for k in ("trials", "compensation",
                                                             "recentre", "hand_eye_check",
                                                             "seed")}}
            for name, s in summaries.items()},
    }
    write_json_atomic(RESULTS / "grasp.json", result)
    lines = ["# Grasp benchmark (benchmarks/grasp.py)", ""]
    for name, s in summaries.items():
        lines += [f"## {name}: {len(s['trials'])} trials, {100 * s['trial_rate']:.1f} % correct, "
                  f"{s['wall_s_per_trial']:.2f} s wall per trial", "",
                  markdown_table(s), f"Failures: {json.dumps(s['failures'])}", ""]
    write_atomic(RESULTS / "grasp.md", "\n".join(lines).encode())
    if paper:
        IMAGES.mkdir(parents=True, exist_ok=True)
        for name in ("chart.png", "heatmap.png"):
            shutil.copyfile(work / "compensated" / name, IMAGES / f"grasp_{name}")
    print(json.dumps({k: result[k] for k in ("pawn_edge_success", "king_edge_success",
                                             "recentre_edge_success")}))


if __name__ == "__main__":
    raise SystemExit(main())
