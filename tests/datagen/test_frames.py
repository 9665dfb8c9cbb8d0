"""One RGB and one segmentation render per image (twin.datagen.frames)."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.datagen.frames import OCCLUDER, FrameRenderer, RenderSettings
from twin.datagen.randomize import draw_params
from twin.datagen.sample import SampleMaker
from twin.datagen.settings import GenerationConfig
from twin.scenes import render

pytestmark = pytest.mark.slow


def test_colour_depth_and_labels_of_one_view(pool_scene):
    model, data = pool_scene.model, pool_scene.data
    camera = render.camera_name(pool_scene, "hand")
    with FrameRenderer(model, RenderSettings(80, 45, shadow_size=256)) as renderer:
        renderer.update(data, camera)
        bgr, depth = renderer.bgr(depth=True)
        assert bgr.shape == (45, 80, 3) and bgr.dtype == np.uint8 and bgr.std() > 1.0
        assert depth.shape == (45, 80) and np.all(depth[depth > 0] < 10.0)
        assert renderer.bgr()[1] is None
        table = model.geom("table").id
        geom_labels = np.zeros(model.ngeom, np.uint8)
        geom_labels[table] = 7
        labels = renderer.labels(geom_labels)
        assert labels.shape == (45, 80) and set(np.unique(labels)) <= {0, 7}
        everything = renderer.labels(np.full(model.ngeom, OCCLUDER, np.uint8))
        assert np.all((everything == OCCLUDER) | (everything == 0))
        assert np.count_nonzero(everything) >= np.count_nonzero(labels)
    with pytest.raises(ValueError, match="exceeds the scene's off-screen buffer"):
        FrameRenderer(model, RenderSettings(4000, 90))


def test_culling_and_leaving_the_boards_out_of_the_segmentation_change_nothing(pool_scene):
    cfg = GenerationConfig(positions=1, width=160, height=90)
    maker = SampleMaker(cfg, scene=pool_scene)
    model = pool_scene.model
    full = FrameRenderer(model, RenderSettings(160, 90, cfg.shadow_size, cfg.samples, cull=False))
    try:
        board = chess.Board()
        params = draw_params(np.random.default_rng(3), board, cfg.ranges)
        placements = maker.stage.apply(params, board).placements
        geom_labels = maker.geom_labels(placements)
        below = maker.under_pieces()
        assert model.geom("table").id in below and model.geom("board").id in below
        images = []
        for renderer, leave_out in ((maker.renderer, below), (full, [])):
            renderer.update(pool_scene.data, maker.camera)
            images.append((renderer.bgr()[0], renderer.labels(geom_labels, leave_out)))
        assert maker.renderer.last_unseen > 0
        (a, la), (b, lb) = images
        assert np.count_nonzero(np.any(a != b, axis=-1)) <= 2
        assert np.count_nonzero(la != lb) <= 2
        assert len(set(np.unique(la)) - {0, OCCLUDER}) == len(placements)
    finally:
        full.close()
        maker.close()
