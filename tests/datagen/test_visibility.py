"""How much of each piece is hidden (twin.datagen.visibility), against the label maps."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin import board_geometry
from twin.datagen.reader import SyntheticDataset
from twin.datagen.visibility import HULL_POINTS, slab_prisms
from twin.perception.projection import project_points

pytestmark = pytest.mark.slow


def test_masks_and_visibility_agree_with_the_pieces(labelled):
    with SyntheticDataset(labelled) as ds:
        for sample in ds:
            labels = sample.label_map()
            occupied = set(np.flatnonzero(sample.occupancy()))
            present = set(np.unique(labels).tolist()) - {0, 255}
            assert present <= {sq + 1 for sq in occupied}
            vis = np.asarray(sample.visibility)
            assert np.all(np.isnan(vis[list(set(range(64)) - occupied)]))
            assert np.all((vis[list(occupied)] >= 0) & (vis[list(occupied)] <= 1))
            for sq in occupied:
                if vis[sq] < 0.3:
                    continue
                x, y, w, h = sample.bbox[sq]
                assert sample.visible_px[sq] == np.count_nonzero(labels == sq + 1)
                # the piece's base centre projects into (or just below) its mask's box
                base = board_geometry.board_to_world(
                    board_geometry.square_centre_board(sq) + sample.offsets[sq], sample.pose())
                u, v = project_points(base, sample.K, sample.T_world_cam)
                assert x - 2 <= u <= x + w + 2 and y <= v <= y + h + 6, chess.square_name(sq)
            assert np.nanmean(vis) > 0.8
            assert sample.joint_qpos.shape == (9,) and sample.K.shape == (3, 3)
            assert set(sample.params()) >= {"lights", "materials", "camera", "sensor"}


def test_slab_prisms_of_a_cube_are_its_square_at_each_level():
    verts = np.array([[x, y, z] for z in (0.0, 1.0) for y in (0.0, 2.0) for x in (0.0, 3.0)])
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 5, 7], [4, 7, 6], [0, 1, 5], [0, 5, 4],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 3, 7], [1, 7, 5]])
    prisms = slab_prisms(verts, faces, slabs=4)
    assert prisms.shape == (4, 2 * HULL_POINTS, 3)
    assert np.allclose(prisms[:, 0, 2], [0.0, 0.25, 0.5, 0.75])
    assert np.allclose(prisms[:, HULL_POINTS, 2], [0.25, 0.5, 0.75, 1.0])
    for prism in prisms:  # every slab's outline is the 3 x 2 rectangle
        xy = prism[:, :2]
        assert np.allclose(xy.min(axis=0), [0.0, 0.0]) and np.allclose(xy.max(axis=0), [3.0, 2.0])
