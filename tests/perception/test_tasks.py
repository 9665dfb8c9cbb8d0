"""The two classification tasks (twin.perception.tasks): classes, crop sizes, crop geometry."""

from __future__ import annotations

import subprocess
import sys

import pytest

from twin.core.piece_classes import PIECE_CLASSES
from twin.perception import crops
from twin.perception.errors import TrainingDataError
from twin.perception.tasks import OCCUPANCY, PIECE, TASKS, crop_geometry, get_task


def test_tasks_name_their_classes_and_the_crops_they_read():
    assert set(TASKS) == {"occupancy", "piece"}
    assert OCCUPANCY.classes == ("empty", "occupied") and OCCUPANCY.crop_hw == (100, 100)
    assert PIECE.classes == PIECE_CLASSES and len(PIECE.classes) == 12
    assert PIECE.crop_hw == (200, 100)  # (H, W) of chesscog's 100 x 200 (W x H) piece crops
    assert get_task("piece") is PIECE


def test_an_unknown_task_is_named():
    with pytest.raises(TrainingDataError, match="unknown task 'pieces'"):
        get_task("pieces")


def test_the_recorded_crop_geometry_is_the_crop_modules():
    geometry = crop_geometry()
    assert geometry["square_px"] == crops.SQUARE_PX == 50
    assert geometry["piece_crop_wh"] == [100, 200]
    assert geometry["occupancy_margin_px"] == 50 and geometry["piece_margin_px"] == 200
    assert geometry["files_a_to_d_mirrored"] is True


def test_tasks_import_without_torch():
    code = "import sys, twin.perception.tasks; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
