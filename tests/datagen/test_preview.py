"""A stored sample with its labels drawn (twin.datagen.preview), and ``datagen preview``."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from twin.cli import main
from twin.datagen.preview import draw_labels
from twin.datagen.reader import SyntheticDataset

pytestmark = pytest.mark.slow


def test_preview_writes_the_drawn_image(labelled, tmp_path):
    out = tmp_path / "preview.png"
    assert main(["datagen", "preview", str(labelled), "--index", "2", "--out", str(out)]) == 0
    drawn = cv2.imread(str(out))
    assert drawn.shape == (540, 960, 3)
    with SyntheticDataset(labelled) as ds:
        assert np.array_equal(drawn, draw_labels(ds.sample(2)))


def test_labels_are_drawn_where_they_belong(labelled):
    with SyntheticDataset(labelled) as ds:
        sample = ds.sample(0)
        plain = sample.image(bgr=True)
        drawn = draw_labels(sample)
    assert drawn.shape == plain.shape and not np.array_equal(drawn, plain)
    for x, y in np.round(np.asarray(sample.corners_px)).astype(int):  # red corner dots
        if 0 <= x < drawn.shape[1] and 0 <= y < drawn.shape[0]:
            b, g, r = drawn[y, x].astype(int)
            assert r > 200 and g < 60 and b < 60
    u, v = np.round(np.asarray(sample.grid_px)[4, 4]).astype(int)  # on a green grid line
    b, g, r = drawn[v, u].astype(int)
    assert g > r and g > b
