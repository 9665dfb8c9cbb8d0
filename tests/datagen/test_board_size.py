"""Tests of twin.datagen.board_size and the scale it sets: 45-60 mm squares in photos."""

from __future__ import annotations

from dataclasses import replace

import chess
import numpy as np
import pytest

from twin import config
from twin.datagen.domains import domain_ranges
from twin.datagen.randomize import Ranges, draw_params
from twin.datagen.settings import GenerationConfig, sample_seed
from twin.perception.projection import project_board
from twin.scenes.placement import place_pieces


def _top_down(height: float = 1.0):
    pose = config.BoardPose()
    K = np.array([[800.0, 0, 640], [0, 800.0, 360], [0, 0, 1]])
    T = np.eye(4)  # optical axis straight down, image x along world x, image y along -y
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[:3, 3] = [pose.x, pose.y, pose.z + height]
    return pose, K, T


def test_a_scaled_board_projects_and_places_its_squares_scaled_about_its_centre():
    pose, K, T = _top_down()
    plain = project_board(pose, K, T)
    large = project_board(pose, K, T, scale=1.2)
    centre = np.array([640.0, 360.0])
    assert np.allclose(large.grid_px - centre, 1.2 * (plain.grid_px - centre))
    assert np.allclose(large.markers_px[1] - centre, 1.2 * (plain.markers_px[1] - centre))
    board = chess.Board("8/8/8/8/8/8/8/R3K3 w - - 0 1")
    at = {p.square: np.array(p.xy) for p in place_pieces(board, pose)}
    scaled = {p.square: np.array(p.xy) for p in place_pieces(board, pose, scale=1.2)}
    mid = np.array([pose.x, pose.y])
    for square in at:
        assert np.allclose(scaled[square] - mid, 1.2 * (at[square] - mid))


def test_only_people_s_photos_draw_other_board_sizes_and_distractors_make_room():
    board = chess.Board()
    assert all(draw_params(np.random.default_rng(i), board, Ranges()).square_size
               == config.SQUARE_SIZE for i in range(20))
    ranges = domain_ranges("wide")
    draws = [draw_params(np.random.default_rng(sample_seed(0, i)), board, ranges)
             for i in range(80)]
    photos = [p for p in draws if p.camera.view == "photo"]
    assert all(p.square_size == config.SQUARE_SIZE for p in draws if p.camera.view != "photo")
    sizes = [p.square_size for p in photos]
    assert min(sizes) >= 0.045 and max(sizes) <= 0.060 and max(sizes) - min(sizes) > 0.01
    for p in photos:
        half = p.board_scale() * config.BOARD_SIZE / 2
        for d in p.distractors:
            if d.active:
                away = np.abs(np.asarray(d.pos[:2]) - p.board_pose[:2])
                assert away.max() > half, "no distractor on the grown board"


@pytest.mark.slow
def test_the_reader_cuts_a_larger_board_where_its_labels_put_it(tmp_path):
    from twin.datagen.reader import SyntheticDataset
    from twin.datagen.run import generate

    ranges = replace(domain_ranges("wide"), photo_share=1.0, square_size=(0.058, 0.060),
                     photo_elevation_deg=(60.0, 90.0), photo_distance=(0.8, 1.0))
    cfg = GenerationConfig(positions=3, seed=2, width=320, height=180, shard_size=3,
                           ranges=ranges)
    generate(tmp_path / "large", cfg, workers=0, progress=False)
    with SyntheticDataset(tmp_path / "large") as ds:
        samples = list(ds)
    scaled = [s for s in samples if s.params()["square_size"] > 0.055]
    assert scaled, "seed 2 keeps some photos"
    for s in scaled:
        assert s.board_scale() == pytest.approx(s.params()["square_size"] / 0.05)
        assert np.allclose(s.geometry().grid_px, s.grid_px, atol=1e-3)
        labels = s.label_map()
        for square, symbol in s.piece_symbols().items():
            if s.visibility[square] > 0.8:  # a piece in view stands over its scaled square
                x, y, w, h = s.bbox[square]
                u, v = s.geometry().squares_px[square].mean(axis=0)
                assert x - 3 <= u <= x + w + 3 and y - 3 <= v <= y + h + 3, symbol
        assert set(np.unique(labels)) & set(range(1, 65))
    for s in samples:
        if s.view != "photo":
            assert s.params()["square_size"] == config.SQUARE_SIZE
