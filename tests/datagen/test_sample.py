"""One sample (twin.datagen.sample): its labels against the image it was rendered with."""

from __future__ import annotations

import numpy as np
import pytest

from twin import board_geometry
from twin.datagen.reader import SyntheticDataset
from twin.perception.markers import detect_markers
from twin.perception.projection import project_points

pytestmark = pytest.mark.slow


def test_markers_lie_where_the_labels_say(labelled):
    errors, seen = [], 0
    with SyntheticDataset(labelled) as ds:
        for sample in ds:
            image = sample.image()
            assert image.shape == (540, 960, 3)
            pose = sample.pose()
            found = detect_markers(image)
            seen += len(found)
            for mid, corners in found.items():
                truth = project_points(
                    board_geometry.board_to_world(board_geometry.marker_corners_board(mid), pose),
                    sample.K, sample.T_world_cam)
                errors.append(np.linalg.norm(corners - truth, axis=1))
            geometry = sample.geometry()
            assert np.allclose(geometry.corners_px, sample.corners_px, atol=1e-3)
            assert np.allclose(geometry.grid_px, sample.grid_px, atol=1e-3)
    errors = np.concatenate(errors)
    assert seen >= 3 * len(ds)  # markers hidden by the gripper now and then, not all
    assert np.median(errors) < 0.6 and errors.max() < 2.0, errors


def test_samples_record_their_seed_view_and_camera(labelled):
    from twin.datagen.settings import sample_seed

    with SyntheticDataset(labelled) as ds:
        for i, sample in enumerate(ds):
            assert int(sample.index) == i and int(sample.seed) == sample_seed(11, i)
            assert sample.view in {"ready", "side_left", "side_right"}
            assert sample.split == ds.manifest.positions[i].split
            assert sample.fen == ds.manifest.positions[i].fen
            R = np.asarray(sample.T_world_cam)[:3, :3]
            assert np.allclose(R.T @ R, np.eye(3), atol=1e-6)  # a rigid pose
