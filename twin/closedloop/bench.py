"""The grasp benchmark: conditions x trials in physics, resumable, summarised as the paper does.

:func:`run_bench` runs every condition (:func:`twin.core.grasp_shifts.conditions`) for
``trials`` independent trials (:class:`~twin.closedloop.trial.GraspRig`), in worker processes,
one condition per task. Each finished condition's trials are appended to ``trials.jsonl`` in the
output folder (flushed and synced), so an interrupted run loses at most the conditions in flight;
``resume`` keeps the finished conditions and runs the rest, after checking that the settings are
the saved ones. The summary (:func:`summarise`) gives each condition's successes and the paper's
category (accurate 10/10, remedied 8-9/10, missed 0-7/10, scaled to the number of trials), the
failure kinds, and the paper's Table 3 columns (:func:`table_columns`).
"""

from __future__ import annotations

import json
import multiprocessing
import os
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

from twin import config
from twin.closedloop.error_model import ErrorModel
from twin.core.grasp_shifts import Condition, conditions
from twin.errors import TwinError
from twin.files import fsync_dir, write_json_atomic

TRIALS_FILE = "trials.jsonl"
SETTINGS_FILE = "settings.json"
SUMMARY_FILE = "summary.json"


class BenchResumeError(TwinError):
    """``--resume`` on a folder whose saved settings differ from the given ones."""


@dataclass
class BenchSettings:
    """What a benchmark run does (saved beside its trials; a resume must match it)."""

    pieces: list[str] = field(default_factory=lambda: list(config.GRASP_PIECES))
    squares: list[str] = field(default_factory=lambda: list(config.GRASP_SQUARES))
    shifts: list = field(default_factory=lambda: list(config.GRASP_SHIFTS))
    directions: list[str] = field(default_factory=lambda: list(config.GRASP_DIRECTIONS))
    trials: int = config.GRASP_TRIALS
    seed: int = 0
    compensation: tuple[float, float] = config.SYSTEM_ERROR_COMPENSATION
    recentre: bool = False
    hand_eye_check: bool = True
    belief: str = "localized"
    error_model: ErrorModel = field(default_factory=ErrorModel)
    speed: float = 1.0
    sweep_step_mm: float | None = None

    def conditions(self) -> list[Condition]:
        """Return the run's conditions (a sweep: 0 to the piece's edge in ``sweep_step_mm``)."""
        if self.sweep_step_mm is None:
            return conditions(self.pieces, self.squares, self.shifts, self.directions)
        from twin.core.grasp_shifts import PIECE_NAMES, edge_shift

        out: list[Condition] = []
        for piece in self.pieces:
            if piece not in PIECE_NAMES:
                conditions([piece], self.squares, [0.0], self.directions)  # raises the error
            edge_mm = edge_shift(PIECE_NAMES[piece]) * 1e3
            count = int(edge_mm / self.sweep_step_mm + 1e-9)
            shifts = [round(i * self.sweep_step_mm, 6) for i in range(count + 1)]
            out += conditions([piece], self.squares, shifts, self.directions)
        return out

    def to_dict(self) -> dict:
        data = asdict(self)
        data["error_model"] = self.error_model.to_dict()
        data["compensation"] = list(self.compensation)
        return data


def _run_condition(args: tuple) -> list[dict]:
    """Worker: run one condition's trials; return their dicts."""
    condition, settings, panda_path = args
    from twin.closedloop.trial import GraspRig

    rig = GraspRig(condition, speed=settings.speed, panda_path=panda_path,
                   capture=settings.belief == "localized" or settings.recentre)
    try:
        return [rig.run(i, settings.seed, settings.error_model, belief=settings.belief,
                        compensation=settings.compensation, recentre=settings.recentre,
                        hand_eye_check=settings.hand_eye_check).to_dict()
                for i in range(settings.trials)]
    finally:
        rig.close()


def read_trials(path: Path) -> list[dict]:
    """Read ``trials.jsonl``; a last line cut short by an interruption is dropped."""
    out = []
    if not path.exists():
        return out
    lines = path.read_text().splitlines()
    for index, line in enumerate(lines):
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            if index != len(lines) - 1:
                raise TwinError(f"{path}: line {index + 1} is not JSON: the file is damaged")
    return out


def keep_finished(path: Path, trials: int) -> set[str]:
    """Return the conditions ``trials.jsonl`` holds ``trials`` trials of; drop the others' lines.

    A condition in flight when a run stopped left only some of its trials: they are removed, so
    that it runs again whole.
    """
    done = read_trials(path)
    counts = Counter(t["key"] for t in done if "key" in t)
    finished = {key for key, n in counts.items() if n >= trials}
    kept = [t for t in done if t.get("key") in finished]
    if len(kept) != len(done):
        with open(path, "w") as fh:
            fh.writelines(json.dumps(t) + "\n" for t in kept)
    return finished


def _check_resume(folder: Path, settings: BenchSettings) -> None:
    saved_path = folder / SETTINGS_FILE
    if not saved_path.exists():
        return
    try:
        saved = json.loads(saved_path.read_text())
    except json.JSONDecodeError:
        raise BenchResumeError(f"{saved_path} is damaged: cannot resume from it") from None
    now = json.loads(json.dumps(settings.to_dict()))
    diff = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
    if diff:
        raise BenchResumeError(f"--resume: {folder} holds a run with other settings "
                               f"({', '.join(diff)} differ); use another --out or the same options")


def run_bench(settings: BenchSettings, out: str | os.PathLike, *, resume: bool = False,
              workers: int = 1, panda_path=None,
              progress: Callable[[int, int], None] | None = None) -> dict:
    """Run (or resume) a benchmark into a folder; return its summary (see the module).

    Raises:
        BenchResumeError: On ``resume`` with other settings.
        TwinError: If the folder already holds a run and ``resume`` is not given.
    """
    folder = Path(out)
    trials_path = folder / TRIALS_FILE
    if trials_path.exists() and not resume:
        raise TwinError(f"{folder} already holds a benchmark run: pass --resume to continue it, "
                        "or choose another --out")
    folder.mkdir(parents=True, exist_ok=True)
    if resume:
        _check_resume(folder, settings)
    write_json_atomic(folder / SETTINGS_FILE, settings.to_dict())
    todo = settings.conditions()
    finished = keep_finished(trials_path, settings.trials)
    pending = [c for c in todo if c.key not in finished]
    total = len(todo) * settings.trials
    count = len(finished) * settings.trials
    if progress:
        progress(count, total)
    tasks = [(c, settings, panda_path) for c in pending]
    if workers > 1 and len(tasks) > 1:
        pool = multiprocessing.get_context("spawn").Pool(min(workers, len(tasks)))
        results = pool.imap(_run_condition, tasks)
    else:
        pool = None
        results = map(_run_condition, tasks)
    try:
        with open(trials_path, "a") as fh:
            for condition, trials in zip(pending, results):
                for t in trials:
                    fh.write(json.dumps({"key": condition.key, **t}) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
                count += len(trials)
                if progress:
                    progress(count, total)
    finally:
        if pool is not None:
            pool.terminate()
            pool.join()
    fsync_dir(folder)
    all_trials = read_trials(trials_path)
    summary = summarise(all_trials, settings)
    write_json_atomic(folder / SUMMARY_FILE, summary)
    return summary


def category(successes: int, trials: int) -> str:
    """Return the paper's category of a condition, scaled to its number of trials."""
    if successes >= trials * config.GRASP_ACCURATE / config.GRASP_TRIALS:
        return "accurate"
    if successes >= trials * config.GRASP_REMEDIED / config.GRASP_TRIALS:
        return "remedied"
    return "missed"


def summarise(trials: list[dict], settings: BenchSettings) -> dict:
    """Return per-condition rates and categories, failure counts and the Table 3 columns."""
    by_key: dict[str, list[dict]] = {}
    for t in trials:
        by_key.setdefault(t["key"], []).append(t)
    per_condition = []
    for key, rows in by_key.items():
        ok = sum(bool(r["correct"]) for r in rows)
        first = rows[0]
        per_condition.append({
            "key": key, "piece": first["piece"], "square": first["square"],
            "shift": first["shift"], "direction": first["direction"],
            "shift_mm": first["shift_mm"], "trials": len(rows), "successes": ok,
            "rate": ok / len(rows), "category": category(ok, len(rows)),
            "failures": dict(Counter(r["failure"] for r in rows if r["failure"])),
        })
    walls = [t["wall_s"] for t in trials]
    looks = [t["look_wall_s"] for t in trials if t.get("look")]
    return {
        "settings": settings.to_dict(),
        "trials": [{k: t[k] for k in ("piece", "square", "shift", "direction", "shift_mm",
                                      "trial", "correct", "failure")} for t in trials],
        "conditions": per_condition,
        "table": table_columns(per_condition),
        "trial_rate": sum(bool(t["correct"]) for t in trials) / max(len(trials), 1),
        "failures": dict(Counter(t["failure"] for t in trials if t["failure"])),
        "wall_s_per_trial": sum(walls) / max(len(walls), 1),
        "look_s_per_trial": sum(looks) / len(looks) if looks else None,
    }


def table_columns(per_condition: list[dict]) -> dict:
    """Return, per piece, the paper's Table 3 columns: the fraction of conditions that succeeded
    (accurate or remedied), their number, and the trial-level success rate.

    Columns: ``centre`` (no shift), ``shifted`` (every shift), ``halfway``, ``edge``, and the
    four directions over every shift; any shift given in mm gets its own column (``7.5mm``).
    """
    table: dict[str, dict] = {}
    for piece in sorted({c["piece"] for c in per_condition}):
        rows = [c for c in per_condition if c["piece"] == piece]
        groups: dict[str, list[dict]] = {"centre": [c for c in rows if c["shift_mm"] == 0],
                                         "shifted": [c for c in rows if c["shift_mm"] > 0]}
        for c in groups["shifted"]:
            name = c["shift"] if isinstance(c["shift"], str) else f"{c['shift']:g}mm"
            groups.setdefault(name, []).append(c)
        for direction in config.GRASP_DIRECTIONS:
            groups[direction] = [c for c in groups["shifted"] if c["direction"] == direction]
        table[piece] = {
            name: {"success": sum(c["category"] != "missed" for c in cs) / len(cs),
                   "n": len(cs),
                   "trial_rate": sum(c["successes"] for c in cs) / sum(c["trials"] for c in cs)}
            for name, cs in groups.items() if cs}
    return table
