"""Tests of twin.closedloop.report: the paper's table beside the twin's, and the charts."""

from __future__ import annotations

from twin.closedloop.bench import BenchSettings, summarise
from twin.closedloop.report import markdown_table, write_report


def _summary():
    rows = []
    for shift, mm, direction in (("centre", 0.0, "-"), ("edge", 15.0, "up"),
                                 ("halfway", 7.5, "left")):
        key = f"pawn_a1_{shift}" + ("" if direction == "-" else f"_{direction}")
        rows += [{"key": key, "piece": "pawn", "square": "a1", "shift": shift,
                  "direction": direction, "shift_mm": mm, "trial": i, "correct": i < 9 or mm == 0,
                  "failure": None, "wall_s": 1.0, "look_wall_s": 0.0, "look": None}
                 for i in range(10)]
    return summarise(rows, BenchSettings())


def test_the_table_puts_the_papers_row_above_the_twins() -> None:
    text = markdown_table(_summary())
    lines = text.splitlines()
    assert lines[0].startswith("| piece | source | centre (n=4) | shifted (n=32)")
    assert lines[2].startswith("| pawn | paper | 100 % | 65 % | 75 % | 31 %")
    assert lines[3].startswith("| pawn | twin | 100 % | 100 %")  # 9/10: remedied
    assert "| pawn | twin, trials | 100 % | 90 %" in text


def test_the_report_writes_its_table_and_charts(tmp_path) -> None:
    paths = write_report(_summary(), tmp_path, sweep=True)
    assert [p.name for p in paths] == ["table.md", "chart.png", "heatmap.png", "sweep.png"]
    for p in paths[1:]:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
