"""The settings of a data set (twin.datagen.settings): round trip, shard ranges, image seeds."""

from __future__ import annotations

import json

import pytest

from twin.datagen.settings import GenerationConfig, sample_seed


def test_config_round_trip():
    cfg = GenerationConfig(positions=10, seed=2, width=320, height=180, shard_size=3)
    assert GenerationConfig.from_dict(json.loads(json.dumps(cfg.to_dict()))) == cfg
    assert cfg.shard_ranges() == [(0, 3), (3, 6), (6, 9), (9, 10)]


def test_unknown_keys_are_refused_and_image_seeds_are_63_bit():
    values = GenerationConfig(positions=2).to_dict()
    values["colour"] = "red"
    with pytest.raises(TypeError):
        GenerationConfig.from_dict(values)
    seeds = {sample_seed(s, i) for s in range(3) for i in range(50)}
    assert len(seeds) == 150 and all(0 <= v < 2 ** 63 for v in seeds)
    assert GenerationConfig(positions=4, shard_size=2).shard_ranges() == [(0, 2), (2, 4)]
