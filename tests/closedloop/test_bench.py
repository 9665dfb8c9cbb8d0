"""Tests of twin.closedloop.bench: categories, the Table 3 columns, a run and its resume."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from twin.closedloop.bench import (BenchResumeError, BenchSettings, category, run_bench,
                                   summarise)
from twin.closedloop.error_model import ErrorModel
from twin.errors import TwinError


def test_the_papers_categories_scale_with_the_trials() -> None:
    assert [category(k, 10) for k in (10, 9, 8, 7, 0)] == \
        ["accurate", "remedied", "remedied", "missed", "missed"]
    assert category(4, 5) == "remedied" and category(3, 5) == "missed"


def _trial(piece, shift, direction, shift_mm, trial, correct):
    key = f"{piece}_a1_{shift}" + ("" if direction == "-" else f"_{direction}")
    return {"key": key, "piece": piece, "square": "a1", "shift": shift, "direction": direction,
            "shift_mm": shift_mm, "trial": trial, "correct": correct,
            "failure": None if correct else "missed", "wall_s": 1.0, "look_wall_s": 0.0,
            "look": None}


def test_the_summary_gives_the_papers_columns_from_the_conditions() -> None:
    trials = [_trial("pawn", "centre", "-", 0.0, i, True) for i in range(10)]
    trials += [_trial("pawn", "edge", "up", 15.0, i, i < 7) for i in range(10)]  # missed
    trials += [_trial("pawn", "edge", "down", 15.0, i, i < 9) for i in range(10)]  # remedied
    summary = summarise(trials, BenchSettings())
    table = summary["table"]["pawn"]
    assert table["centre"]["success"] == 1.0 and table["edge"]["success"] == 0.5
    assert table["up"]["success"] == 0.0 and table["down"]["success"] == 1.0
    assert table["edge"]["trial_rate"] == pytest.approx(0.8)
    assert summary["failures"] == {"missed": 4}
    assert {t["failure"] for t in summary["trials"]} == {None, "missed"}


@pytest.mark.slow
def test_a_run_writes_every_trial_and_resumes_without_redoing_them(tmp_path) -> None:
    settings = BenchSettings(pieces=["king"], squares=["h8"], shifts=["centre"], trials=2,
                             belief="truth", error_model=ErrorModel.zero())
    summary = run_bench(settings, tmp_path)
    assert len(summary["trials"]) == 2 and summary["trial_rate"] == 1.0
    lines = (tmp_path / "trials.jsonl").read_text().splitlines()
    assert [json.loads(line)["trial"] for line in lines] == [0, 1]
    with pytest.raises(TwinError, match="--resume"):
        run_bench(settings, tmp_path)
    with pytest.raises(BenchResumeError, match="trials"):
        run_bench(replace(settings, trials=3), tmp_path, resume=True)
    (tmp_path / "trials.jsonl").write_text(lines[0] + "\n" + lines[1][:20])  # cut short
    again = run_bench(settings, tmp_path, resume=True)
    assert len(again["trials"]) == 2
    assert (tmp_path / "trials.jsonl").read_text().count("\n") == 2


def test_a_sweep_steps_each_piece_from_its_centre_to_its_edge() -> None:
    conds = BenchSettings(squares=["a1"], directions=["up"], sweep_step_mm=5.0).conditions()
    assert sorted({(c.piece, c.shift) for c in conds}) == [
        ("king", 0.0), ("king", 5.0), ("pawn", 0.0), ("pawn", 5.0), ("pawn", 10.0),
        ("pawn", 15.0)]
