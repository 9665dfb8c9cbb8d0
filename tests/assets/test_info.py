"""Tests of twin.assets.info: the assets summary, measured from the generated meshes."""

import json

import chess
import pytest

from twin import config
from twin.assets.info import assets_info


@pytest.fixture(scope="module")
def info():
    return assets_info()


def test_the_summary_is_json_with_the_board_and_the_markers(info):
    assert json.loads(json.dumps(info)) == info
    assert set(info) == {"board", "markers", "pieces"}
    assert info["board"]["size_m"] == config.BOARD_SIZE
    assert info["board"]["border_m"] == pytest.approx(0.04)
    assert info["markers"]["ids"] == {"a1": 1, "h1": 2, "h8": 3, "a8": 4}
    centres = info["markers"]["centres_board_m"]
    assert set(centres) == {"1", "2", "3", "4"}
    assert centres["1"][0] < 0 < centres["3"][0] and centres["1"][1] < 0 < centres["3"][1]


def test_each_piece_is_measured_close_to_its_spec_and_watertight(info):
    assert list(info["pieces"]) == [chess.piece_name(t) for t in chess.PIECE_TYPES]
    for name, piece in info["pieces"].items():
        assert piece["height_m"] == pytest.approx(piece["spec_height_m"], abs=1e-4), name
        assert piece["base_width_m"] == pytest.approx(piece["spec_base_width_m"], abs=1e-4), name
        assert piece["watertight"] and piece["faces"] > 0
