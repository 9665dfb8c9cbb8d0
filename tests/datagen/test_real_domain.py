"""The fixed domain of the rendered real sets: outside the synthetic training ranges, and checked.

No rendering.
"""

from __future__ import annotations

import dataclasses

import pytest

from twin.datagen.errors import RealSetError
from twin.datagen.randomize import Ranges
from twin.datagen.real_domain import REAL_DOMAIN, RealDomain, domain_gap


def test_domain_lies_outside_the_training_ranges():
    gap = domain_gap(REAL_DOMAIN)
    for key in ("key_kelvin", "fill_kelvin", "key_elevation_deg", "ambient", "blur_sigma",
                "noise_sigma", "white_balance_error", "gamma", "board_rgb", "white_rgb",
                "black_rgb", "table_rgb", "piece_specular"):
        assert key in gap, key
    # A domain drawn from the training palette and ranges has (almost) no gap: the check can fail.
    inside = dataclasses.replace(
        REAL_DOMAIN, key_kelvin=4500.0, fill_kelvin=5000.0, key_intensity=0.6, fill_intensity=0.2,
        key_elevation_deg=50.0, key_distance=1.6, key_cutoff_deg=35.0, fill_elevation_deg=40.0,
        ambient=0.15, exposure_stops=0.0, gamma=1.0, white_balance=(1.02, 1.0, 0.99),
        blur_sigma=0.8, noise_sigma=2.0, vignetting=0.0, board_rgb=(0.95, 0.90, 0.80),
        board_specular=0.2, board_shininess=0.3, white_rgb=(0.93, 0.87, 0.74),
        black_rgb=(0.08, 0.06, 0.05), piece_specular=0.3, piece_shininess=0.4,
        table_rgb=(0.72, 0.72, 0.72), wall_rgb=(0.92, 0.92, 0.90))
    assert set(domain_gap(inside)) == {"image_format"}
    # Ranges widened to hold the real domain's lights close that part of the gap.
    wide = Ranges(kelvin=(2000.0, 10000.0), ambient=(0.0, 0.3))
    assert not {"key_kelvin", "fill_kelvin", "ambient"} & set(domain_gap(REAL_DOMAIN, wide))


def test_domain_rejects_unknown_looks():
    with pytest.raises(RealSetError):
        RealDomain(table_look="marble")
