"""Per-image parameters (twin.datagen.randomize): seeded, recorded as JSON, within the ranges."""

from __future__ import annotations

import json

import chess
import numpy as np

from twin import config
from twin.datagen.randomize import Ranges, draw_params, kelvin_to_rgb, params_to_json
from twin.datagen.settings import sample_seed


def test_params_are_seeded_recorded_and_in_range():
    board = chess.Board("r1bqkb1r/pppp1ppp/2n2n2/4p3/2B1P3/5N2/PPPP1PPP/RNBQK2R w KQkq - 4 4")
    ranges = Ranges()
    a = draw_params(np.random.default_rng(sample_seed(0, 7)), board, ranges)
    b = draw_params(np.random.default_rng(sample_seed(0, 7)), board, ranges)
    c = draw_params(np.random.default_rng(sample_seed(0, 8)), board, ranges)
    assert params_to_json(a) == params_to_json(b) != params_to_json(c)
    values = json.loads(params_to_json(a))
    assert set(values["offsets"]) == {chess.square_name(s) for s in board.piece_map()}
    assert max(abs(v) for xy in values["offsets"].values() for v in xy) <= ranges.piece_offset
    king = values["offsets"]["e8"]
    assert max(abs(v) for v in king) <= (config.SQUARE_SIZE - 0.040) / 2
    assert abs(values["board_pose"][0]) <= ranges.board_shift
    assert {light["name"] for light in values["lights"]} == {"key", "fill", "ceiling"}
    assert ranges.jpeg_quality[0] <= values["sensor"]["jpeg_quality"] <= ranges.jpeg_quality[1]
    assert sample_seed(0, 7) != sample_seed(1, 7) and sample_seed(0, 7) == sample_seed(0, 7)


def test_colour_temperature_goes_from_warm_to_cool():
    warm, neutral, cool = (np.asarray(kelvin_to_rgb(k)) for k in (2700, 5500, 9000))
    assert warm[0] > warm[2] and cool[2] > cool[0]  # red-heavy at 2700 K, blue-heavy at 9000 K
    assert warm[2] < neutral[2] < cool[2]
    assert np.all((warm >= 0) & (warm <= 1.0 + 1e-9))
