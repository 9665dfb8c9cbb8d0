"""Tests of twin.datagen.domains and the wide domain: people's photos, other boards, a phone."""

from __future__ import annotations

import json

import chess
import numpy as np
import pytest

from twin.datagen.domains import DOMAINS, domain_ranges
from twin.datagen.errors import UnknownDomainError
from twin.datagen.props import BOARD_LOOKS
from twin.datagen.randomize import Ranges, draw_params, params_to_json
from twin.datagen.settings import GenerationConfig, sample_seed
from twin.scenes.sensor import phone_processing

BOARD = chess.Board()


def _draws(ranges: Ranges, n: int):
    return [draw_params(np.random.default_rng(sample_seed(0, i)), BOARD, ranges)
            for i in range(n)]


def test_the_presets_are_named_and_an_unknown_one_is_refused():
    assert domain_ranges("robot") == Ranges()
    assert domain_ranges("wide").domain == "wide"
    assert DOMAINS == ("robot", "wide")
    with pytest.raises(UnknownDomainError, match="desert.*robot, wide"):
        domain_ranges("desert")


def test_the_robot_domain_draws_nothing_of_the_wide_one():
    for p in _draws(Ranges(), 40):
        assert p.camera.view != "photo" and p.camera.photo is None
        assert p.materials["board"].look == "printed"
        assert p.sensor.sharpen == 0.0 and p.sensor.downscale == 1.0
        assert p.domain == "robot"


def test_the_wide_domain_draws_photos_from_every_side_and_records_its_ranges():
    ranges = domain_ranges("wide")
    draws = _draws(ranges, 80)
    photos = [p.camera.photo for p in draws if p.camera.view == "photo"]
    assert 0.3 < len(photos) / len(draws) < 0.7
    sides = {int(ph["azimuth_deg"] // 90) for ph in photos}
    assert sides == {0, 1, 2, 3}
    lo, hi = ranges.photo_elevation_deg
    assert all(lo <= ph["elevation_deg"] <= hi for ph in photos)
    assert all(ranges.photo_distance[0] <= ph["distance"] <= ranges.photo_distance[1]
               for ph in photos)
    looks = {p.materials["board"].look for p in draws}
    assert len(looks) >= 4 and looks <= {"printed", *BOARD_LOOKS}
    assert any(p.materials["piece_white"].look not in ("boxwood", "ivory", "maple",
                                                       "white_plastic") for p in draws)
    assert all(0.35 <= p.sensor.downscale <= 1.0 for p in draws)
    assert any(p.sensor.sharpen > 0.5 for p in draws)
    labels = json.loads(params_to_json(draws[0]))  # what every image's labels record
    assert labels["domain"] == "wide" and "sharpen" in labels["sensor"]
    assert {"captured", "piece_scale", "folds", "square_size"} <= set(labels)
    assert any(json.loads(params_to_json(p))["piece_scale"] for p in draws)
    assert any(json.loads(params_to_json(p))["folds"] for p in draws)
    assert len({json.loads(params_to_json(p))["square_size"] for p in draws}) > 10
    recorded = GenerationConfig(positions=1, ranges=ranges).to_dict()["ranges"]
    assert recorded["domain"] == "wide" and recorded["photo_share"] == ranges.photo_share
    assert recorded["captured_share"] == 0.6 and recorded["fold_share"] == 0.4
    assert tuple(recorded["square_size"]) == (0.045, 0.060)
    assert tuple(recorded["piece_height_scale"]) == (0.88, 1.12)
    assert GenerationConfig.from_dict(GenerationConfig(positions=1, ranges=ranges).to_dict()
                                      ).ranges == ranges


def test_a_phone_s_processing_sharpens_and_softens_and_is_off_by_default():
    rng = np.random.default_rng(0)
    image = rng.integers(0, 256, (60, 80, 3), dtype=np.uint8)
    assert np.array_equal(phone_processing(image), image)
    detail = lambda x: float(np.abs(np.diff(x.astype(float), axis=1)).mean())  # noqa: E731
    smooth = np.repeat(np.repeat(rng.integers(60, 200, (15, 20, 3), dtype=np.uint8), 4, 0), 4, 1)
    assert detail(phone_processing(smooth, sharpen=1.0)) > detail(smooth)
    assert detail(phone_processing(image, downscale=0.4)) < 0.7 * detail(image)


@pytest.mark.slow
def test_a_wide_photo_is_labelled_through_its_own_camera_and_cut_as_seen(tmp_path):
    from twin.datagen.reader import SyntheticDataset
    from twin.datagen.run import generate

    cfg = GenerationConfig(positions=6, seed=3, width=320, height=180, shard_size=6,
                           ranges=domain_ranges("wide"))
    generate(tmp_path / "wide", cfg, workers=0, progress=False)
    with SyntheticDataset(tmp_path / "wide") as ds:
        samples = list(ds)
        photos = [s for s in samples if s.params()["camera"]["view"] == "photo"]
        assert photos, "seed 3 draws photos"
        for s in photos:
            corners = np.asarray(s.corners_px)
            assert np.all((corners >= 0) & (corners < [320, 180]))
            labels = s.label_map()
            assert set(np.unique(labels)) & set(range(1, 65)), "pieces are labelled"
            view, at = s.seen()
            assert sorted(at.tolist()) == list(range(64))
            assert s.piece_crops().shape[0] == int(s.occupancy().sum())
        turned = [s for s in photos if (np.asarray(s.seen()[1]) != np.arange(64)).any()]
        assert turned, "some photo stands on another side than White's"
