"""Tests of twin.robot.gestures: wrist keyframes and the gestures in physics."""

from __future__ import annotations

import numpy as np
import pytest

from twin.robot.errors import UnknownGestureError
from twin.robot.gestures import GESTURES, GestureReport, keyframes, perform


def test_keyframes_offset_one_wrist_joint_and_end_at_the_start() -> None:
    start = np.linspace(-1.0, 1.0, 7)
    for name, table in GESTURES.items():
        frames = keyframes(name, start)
        assert len(frames) == len(table) + 1
        assert np.array_equal(frames[-1][0], start) and frames[-1][1] == 0.0
        for (q, hold), (joint, offset, wait) in zip(frames, table):
            assert joint >= 4  # the wrist: joints 5 to 7
            assert q[joint] - start[joint] == pytest.approx(offset) and hold == wait
            assert np.array_equal(np.delete(q, joint), np.delete(start, joint))
    assert np.array_equal(start, np.linspace(-1.0, 1.0, 7))  # not changed


def test_an_unknown_gesture_names_the_known_ones() -> None:
    with pytest.raises(UnknownGestureError, match="nod, shake, look, away"):
        keyframes("wave", np.zeros(7))


def test_the_report_as_json() -> None:
    report = GestureReport("nod", True, 1.23456, 0.004321, [], 2.5)
    assert report.to_dict() == {"gesture": "nod", "success": True, "duration_s": 1.235,
                                "max_tracking_error_rad": 0.0043, "disturbed": [],
                                "simulation_wall_s": 2.5}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(GESTURES))
def test_gestures_run(name: str, make_runner) -> None:
    runner = make_runner()
    report = perform(runner, name)
    assert report.success, report
    assert report.duration > 0.3
    assert np.abs(runner.executor.arm_q() - runner.home).max() < 0.01


def test_unknown_gesture(make_runner) -> None:
    with pytest.raises(UnknownGestureError, match="wave"):
        perform(make_runner(), "wave")
