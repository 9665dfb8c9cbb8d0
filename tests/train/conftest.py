"""Fixtures of the training tests: the small data sets are made once per session, lazily.

``tiny``: a ten-image synthetic data set at 480 x 270 (two shards); ``finetune_sets``: three
piece-square photos, a one-position game set and an untrained small_cnn base checkpoint;
``toy_arrays``: a maker of separable crops (class k is a flat colour with noise).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

TINY_POSITIONS, TINY_SEED, TINY_SIZE, TINY_SHARD = 10, 3, (480, 270), 5
PHOTOS = "img_C0_R0_r0.png,img_C1_R0_r0.png,img_C0_R0_r1.png"
PGN = '[Event "t"]\n[Result "*"]\n\n1. e4 e5 2. Nf3 *\n'


@pytest.fixture(scope="session")
def tiny(tmp_path_factory) -> Path:
    from twin.datagen.run import generate
    from twin.datagen.settings import GenerationConfig

    folder = tmp_path_factory.mktemp("train") / "tiny"
    cfg = GenerationConfig(positions=TINY_POSITIONS, seed=TINY_SEED, width=TINY_SIZE[0],
                           height=TINY_SIZE[1], shard_size=TINY_SHARD)
    generate(folder, cfg, workers=0, progress=False)
    return folder


@pytest.fixture(scope="session")
def finetune_sets(tmp_path_factory) -> tuple[Path, Path, Path]:
    """(piece-square folder, game-set folder, base checkpoint folder)."""
    from twin.datagen.real_set import render_game_set, render_piece_square
    from twin.train import models
    from twin.train.checkpoint import save_checkpoint

    root = tmp_path_factory.mktemp("finetune")
    render_piece_square(root / "ps", width=640, height=360, images=PHOTOS, progress=False)
    (root / "g.pgn").write_text(PGN)
    render_game_set(root / "g", root / "g.pgn", [1], width=640, height=360, progress=False)
    base = save_checkpoint(root / "base", models.build_model("small_cnn", 12),
                           {"task": "piece", "arch": "small_cnn", "input_hw": [64, 32]})
    return root / "ps", root / "g", base


def _toy_arrays(n_per_class: int = 4, hw=(32, 32), classes: int = 2, seed: int = 0):
    from twin.train.data import CropArrays

    rng = np.random.default_rng(seed)
    xs, ys = [], []
    for k in range(classes):
        base = np.array([40 + 180 * (k % 2), 60 + 60 * (k // 2), 200 - 150 * (k % 2)], np.float64)
        for _ in range(n_per_class):
            xs.append(np.clip(base + rng.normal(0, 12, (*hw, 3)), 0, 255).astype(np.uint8))
            ys.append(k)
    n = len(ys)
    return CropArrays(np.stack(xs), np.array(ys, np.int64), np.full(n, -1), np.zeros(n, np.int64))


@pytest.fixture(scope="session")
def toy_arrays():
    """``toy_arrays(n_per_class=4, hw=(32, 32), classes=2, seed=0)``: separable CropArrays."""
    return _toy_arrays
