"""Tests of twin.datagen.proportions and .piece_stretch: other proportions, stretched per image."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.core.transforms import quat_matrix
from twin.datagen.domains import domain_ranges
from twin.datagen.piece_stretch import PieceShapes
from twin.datagen.proportions import PIECE_MESHES, TYPE_HEIGHT_SPREAD, draw_proportions
from twin.datagen.randomize import Ranges, draw_params


def test_no_range_draws_nothing_and_a_range_scales_every_type():
    rng = np.random.default_rng(0)
    state = rng.bit_generator.state
    assert draw_proportions(rng, (1.0, 1.0), (1.0, 1.0)) == {}
    assert rng.bit_generator.state == state
    drawn = draw_proportions(rng, (0.9, 1.1), (0.88, 1.12))
    assert set(drawn) == set(PIECE_MESHES)
    widths = {w for w, _ in drawn.values()}
    assert len(widths) == 1 and 0.9 <= widths.pop() <= 1.1, "one width for the whole set"
    heights = [h for _, h in drawn.values()]
    assert len(set(heights)) == len(heights), "each type its own height"
    lo, hi = 0.88 * (1 - TYPE_HEIGHT_SPREAD), 1.12 * (1 + TYPE_HEIGHT_SPREAD)
    assert all(lo <= h <= hi for h in heights)
    assert all(p.piece_scale == {} for p in (draw_params(np.random.default_rng(i),
                                                         chess.Board(), Ranges())
                                             for i in range(10)))
    wide = [draw_params(np.random.default_rng(i), chess.Board(), domain_ranges("wide"))
            for i in range(10)]
    assert all(set(p.piece_scale) == set(PIECE_MESHES) for p in wide)


def _body_verts(model, geom: int) -> np.ndarray:
    mesh = model.geom_dataid[geom]
    v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    verts = model.mesh_vert[v0:v0 + nv].astype(float)
    return verts @ quat_matrix(model.geom_quat[geom]).T + model.geom_pos[geom]


def test_meshes_stretch_about_the_base_and_come_back_exactly(pool_scene):
    model = pool_scene.model
    king = model.mesh("king").id
    geom = int(np.flatnonzero(model.geom_dataid == king)[0])
    before = _body_verts(model, geom)
    compiled = model.mesh_vert.copy()
    shapes = PieceShapes(model)
    try:
        assert shapes.apply({}) == []
        assert shapes.apply({"king": [1.1, 0.8]}) == [king]
        assert shapes.apply({"king": [1.1, 0.8]}) == [], "unchanged: nothing to upload"
        after = _body_verts(model, geom)
        base = before[:, 2].min()
        assert after[:, 2].min() == pytest.approx(base, abs=1e-6), "the base stays put"
        assert after[:, 2].max() == pytest.approx(0.8 * before[:, 2].max(), rel=1e-5)
        radius = lambda v: np.hypot(v[:, 0], v[:, 1]).max()  # noqa: E731
        assert radius(after) == pytest.approx(1.1 * radius(before), rel=1e-5)
        n0, nn = model.mesh_normaladr[king], model.mesh_normalnum[king]
        assert np.allclose(np.linalg.norm(model.mesh_normal[n0:n0 + nn], axis=1), 1.0, atol=1e-5)
        v0, nv = model.mesh_vertadr[king], model.mesh_vertnum[king]
        assert model.geom_rbound[geom] >= np.linalg.norm(model.mesh_vert[v0:v0 + nv], axis=1).max()
        pawn = model.mesh("pawn").id
        assert np.array_equal(model.mesh_vert[model.mesh_vertadr[pawn]:][:10],
                              compiled[model.mesh_vertadr[pawn]:][:10]), "other meshes untouched"
        assert shapes.apply({}) == [king]
    finally:
        shapes.apply({})  # the session's scene as it was, whatever failed
    assert np.array_equal(model.mesh_vert, compiled), "the compiled shape again, bit for bit"


@pytest.mark.slow
def test_stretched_pieces_render_taller_and_their_visibility_follows():
    from twin.datagen.sample import SampleMaker
    from twin.datagen.settings import GenerationConfig
    from twin.datagen.visibility import exact_unoccluded_px
    from twin.scenes import render

    maker = SampleMaker(GenerationConfig(positions=1, seed=1, width=320, height=180))
    board = chess.Board("4k3/8/8/8/8/8/8/R3K3 w - - 0 1")
    params = draw_params(np.random.default_rng(0), board, Ranges())
    camera = render.camera_name(maker.scene, "hand")
    squares = [chess.A1, chess.E1, chess.E8]
    counts = {}
    for name, scale in (("built", {}), ("tall", {n: [1.1, 1.12] for n in PIECE_MESHES})):
        params.piece_scale = scale
        staged = maker.stage.apply(params, board)
        maker.renderer.upload_meshes(staged.meshes)
        maker.visibility.stretch(scale)
        maker.renderer.update(maker.scene.data, camera)
        labels_of = maker.geom_labels(staged.placements)
        labels = maker.renderer.labels(labels_of)
        K = render.intrinsics(maker.scene, "hand", 320, 180).matrix()
        T = render.extrinsics(maker.scene, "hand")
        vis = maker.visibility.estimate(labels, staged.placements, maker.scene.data, K, T)
        exact = exact_unoccluded_px(maker.renderer, maker.scene, staged.placements, labels_of,
                                    camera)
        counts[name] = exact[squares]
        silhouette = vis.visible_px[squares] + vis.hidden_px[squares]
        assert np.all(np.abs(silhouette - exact[squares]) <= 0.25 * exact[squares] + 4), name
    assert np.all(counts["tall"] > 1.15 * counts["built"]), counts
