"""Tests of twin.datagen.folds: the creases of a folded board."""

from __future__ import annotations

from dataclasses import replace

import chess
import numpy as np
import pytest

from twin.datagen.domains import domain_ranges
from twin.datagen.folds import CREASES, DARK_ALPHA, LIGHT_ALPHA, OFFSET, WIDTH, FoldParams, \
    crease_name, draw_folds
from twin.datagen.randomize import Ranges, draw_params
from twin.scenes.builder import PARKED_GROUP


def test_folds_are_drawn_only_where_asked_and_never_on_solid_wood():
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    assert draw_folds(rng, 0.0, "vinyl_green") == []
    assert rng.bit_generator.state == state
    assert all(draw_folds(np.random.default_rng(i), 1.0, "wood_dark") == [] for i in range(20))
    kinds = set()
    for i in range(60):
        folds = draw_folds(np.random.default_rng(i), 1.0, "vinyl_brown")
        assert folds and len({f.crease for f in folds}) == len(folds) <= 2
        kinds.add(len(folds))
        for f in folds:
            assert f.crease in CREASES and abs(f.offset) <= OFFSET
            assert WIDTH[0] <= f.width <= WIDTH[1]
            grey, alpha = f.rgba[0], f.rgba[3]
            assert f.rgba[:3] == [grey] * 3 and grey in (0.0, 1.0)
            lo, hi = LIGHT_ALPHA if grey == 1.0 else DARK_ALPHA
            assert lo <= alpha <= hi
    assert kinds == {1, 2}, "folded in half and in quarters"
    board = chess.Board()
    assert all(draw_params(np.random.default_rng(i), board, Ranges()).folds == []
               for i in range(10))
    wide = [draw_params(np.random.default_rng(i), board, domain_ranges("wide")) for i in range(80)]
    assert 0.15 < sum(bool(p.folds) for p in wide) / len(wide) < 0.6


def test_the_stage_shows_the_creases_asked_for_and_parks_the_others(pool_scene):
    from twin.datagen.apply import Stage

    stage = Stage(pool_scene)
    m = pool_scene.model
    params = draw_params(np.random.default_rng(1), chess.Board(), Ranges())
    params.folds = [FoldParams("files", 0.002, 0.0025, [1.0, 1.0, 1.0, 0.3])]
    try:
        stage.apply_folds(params)
        files, ranks = (m.geom(crease_name(c)).id for c in ("files", "ranks"))
        assert m.geom_group[ranks] == PARKED_GROUP and m.geom_group[files] != PARKED_GROUP
        assert m.geom_size[files, 0] == pytest.approx(0.00125)
        assert m.geom_pos[files, 0] == pytest.approx(0.002)
        assert m.mat_rgba[m.mat(crease_name("files")).id][3] == pytest.approx(0.3)
        assert sorted(stage.fold_geoms()) == sorted([files, ranks])
    finally:
        params.folds = []
        stage.apply_folds(params)
    assert all(m.geom_group[g] == PARKED_GROUP for g in stage.fold_geoms())


@pytest.mark.slow
def test_a_crease_shows_in_the_image_and_leaves_the_labels_alone():
    from twin.datagen.sample import SampleMaker
    from twin.datagen.settings import GenerationConfig

    ranges = replace(Ranges(), fold_share=1.0)
    maker = SampleMaker(GenerationConfig(positions=1, seed=4, width=320, height=180,
                                         ranges=ranges))
    fen = "4k3/8/8/3p4/4P3/8/8/4K3 w - - 0 1"
    import twin.datagen.sample as sample_module

    drawn = sample_module.draw_params
    made = {}
    try:
        for name, folds in (("flat", []), ("folded", [
                FoldParams("ranks", 0.0, 0.003, [0.0, 0.0, 0.0, 0.3]),
                FoldParams("files", 0.0, 0.003, [0.0, 0.0, 0.0, 0.3])])):
            def with_folds(*args, folds=folds, **kwargs):
                params = drawn(*args, **kwargs)
                params.folds = folds
                return params
            sample_module.draw_params = with_folds
            made[name] = maker.make(0, fen, "train")
    finally:
        sample_module.draw_params = drawn
    flat, folded = made["flat"], made["folded"]
    assert flat.image != folded.image, "the creases show"
    assert flat.labels == folded.labels, "and hide no label"
    assert np.array_equal(flat.visible_px, folded.visible_px)
    assert '"crease":"ranks"' in folded.params
