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
#: The positions of ``photos``: three renders labelled in chesscog's layout.
PHOTO_FENS = ("rnbqkbnr/pppppppp/8/8/4P3/8/PPPP1PPP/RNBQKBNR b KQkq - 0 1",
              "r1bqkb1r/pppp1ppp/2n2n2/4p3/2B1P3/5N2/PPPP1PPP/RNBQK2R w KQkq - 4 4",
              "8/5k2/3p4/1p1Pp2p/pP2Pp1P/P4P1K/8/8 b - - 99 50")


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


@pytest.fixture(scope="session")
def photos(tmp_path_factory):
    """Three small renders of the ready view, labelled as chesscog labels its photos."""
    import json

    import cv2

    from twin.perception.projection import project_board
    from twin.scenes.builder import build_scene
    from twin.scenes.render import SceneRenderer, extrinsics, intrinsics

    folder = tmp_path_factory.mktemp("photos")
    rng = np.random.default_rng(0)
    for i, fen in enumerate(PHOTO_FENS):
        scene = build_scene(fen=fen)
        with SceneRenderer(scene) as renderer:
            image = renderer.render("ready", 640, 360)
        K = intrinsics(scene, "ready", 640, 360).matrix()
        corners = np.asarray(project_board(scene.config.board_pose, K,
                                           extrinsics(scene, "ready")).corners_px)
        cv2.imwrite(str(folder / f"photo{i}.png"), image[:, :, ::-1])
        (folder / f"photo{i}.json").write_text(json.dumps(
            {"fen": fen, "corners": corners[rng.permutation(4)].tolist(), "white_turn": True}))
    return folder
