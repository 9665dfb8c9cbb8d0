"""Tests of twin.closedloop.fit: the predicted table, the loss and the grid search."""

from __future__ import annotations

import numpy as np
import pytest

from twin import config
from twin.closedloop.capture_map import CaptureMap
from twin.closedloop.fit import grid_search, loss, paper_interval, predict_table

AXIS = np.arange(-0.024, 0.0241, 0.003)


def _disk_map(piece: str, radius: float) -> CaptureMap:
    x, y = np.meshgrid(AXIS, AXIS)
    return CaptureMap(piece, AXIS, (np.hypot(x, y) <= radius).astype(float))


MAPS = {"pawn": _disk_map("pawn", 0.012), "king": _disk_map("king", 0.012)}
SAMPLES = {s: np.zeros((50, 2)) for s in config.GRASP_SQUARES}


def test_a_bias_towards_the_base_makes_up_the_worst_direction() -> None:
    table = predict_table(MAPS, SAMPLES, (0.0, -0.006), 0.001)["table"]["pawn"]
    assert table["centre"] == pytest.approx(1.0)
    assert table["up"] < table["down"] and table["edge"] < table["halfway"]


def test_the_search_prefers_the_papers_trend_over_a_perfect_robot() -> None:
    perfect = loss(predict_table(MAPS, SAMPLES, (0.0, 0.0), 0.0005)["table"])
    found = grid_search(MAPS, SAMPLES, [0.0, -4.0], [0.0, -6.0], [0.5, 2.0],
                        compensation=(0.0, 0.0))
    assert found["loss"] <= perfect and len(found["points"]) == 8
    assert found["bias_board_mm"][1] == -6.0  # towards the base: "up" fails most


def test_the_papers_spread_contains_its_own_figure() -> None:
    for piece, columns in config.PAPER_TABLE3.items():
        for column in ("centre", "edge", "up"):
            lo, hi = paper_interval(piece, column)
            assert lo <= columns[column] <= hi
    assert paper_interval("pawn", "up")[0] == 0.0
