"""``benchmarks/datagen.py``: its one-process stage profile runs on the generator as it is.

The profile calls the generator's internals (staging, geometry, renderer, visibility); when
one of them changes, this test breaks instead of the benchmark at the end of a long run.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("bench_datagen", ROOT / "benchmarks" / "datagen.py")
bench = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench)


@pytest.mark.slow
def test_the_stage_profile_times_every_stage_of_a_sample():
    profile = bench.stage_profile(160, 90, 2)
    stages = ("draw + stage + camera", "render RGB", "render segmentation", "visibility",
              "sensor effects", "encode JPEG + label PNG")
    assert tuple(profile["ms_per_image"]) == stages
    assert all(v >= 0 for v in profile["ms_per_image"].values())
    assert profile["total_ms"] == pytest.approx(sum(profile["ms_per_image"].values()), abs=0.5)
    assert profile["ms_per_image"]["render RGB"] > 0
