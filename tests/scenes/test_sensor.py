"""The sensor model: noise of the requested sigma, the same for a seed; gains and response."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from twin.scenes.sensor import (AUTO_EXPOSURE_TARGET, AUTO_GAIN_RANGE, NOISE_MARGIN, Sensor,
                               add_noise)

W, H = 320, 180


@dataclass
class _Params:
    exposure_stops: float = 0.0
    gamma: float = 1.0
    white_balance: tuple = (1.0, 1.0, 1.0)
    blur_sigma: float = 0.0
    noise_sigma: float = 3.0
    noise_shift: tuple = (5, 7)
    sharpen: float = 0.0
    downscale: float = 1.0


def _grey(level: int) -> np.ndarray:
    return np.full((H, W, 3), level, np.uint8)


def test_capture_noise_has_the_sigma_and_repeats_with_the_seed():
    image = _grey(128)
    a = add_noise(image, 2.5, np.random.default_rng(3))
    b = add_noise(image, 2.5, np.random.default_rng(3))
    c = add_noise(image, 2.5, np.random.default_rng(4))
    assert a.dtype == np.uint8 and a.shape == image.shape
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    diff = a.astype(float) - 128.0
    assert abs(diff.std() - 2.5) < 0.05 and abs(diff.mean()) < 0.05
    assert add_noise(image, 0.0, np.random.default_rng(3)) is image


def test_sensor_noise_has_the_sigma_and_repeats_with_the_seed():
    image = _grey(int(AUTO_EXPOSURE_TARGET))  # auto gains 1: the response is the identity
    sensor = Sensor(W, H, seed=11)
    assert np.allclose(sensor.auto_gains(image), 1.0)
    out, gains = sensor.apply(image, _Params())
    assert gains == [1.0, 1.0, 1.0]
    diff = out.astype(float) - AUTO_EXPOSURE_TARGET
    assert abs(diff.std() - 3.0) < 0.1 and abs(diff.mean()) < 0.1
    again, _ = Sensor(W, H, seed=11).apply(image, _Params())
    other, _ = Sensor(W, H, seed=12).apply(image, _Params())
    shifted, _ = sensor.apply(image, _Params(noise_shift=(NOISE_MARGIN - 1, 0)))
    assert np.array_equal(out, again)
    assert not np.array_equal(out, other) and not np.array_equal(out, shifted)


def test_sensor_response_follows_exposure_error_and_auto_gains():
    sensor = Sensor(W, H, seed=0)
    dark = _grey(88)  # auto exposure brings it up to the target level (gain 1.25)
    np.testing.assert_allclose(sensor.auto_gains(dark), AUTO_EXPOSURE_TARGET / 88.0)
    np.testing.assert_allclose(sensor.auto_gains(_grey(250)), AUTO_GAIN_RANGE[0])  # limited
    out, _ = sensor.apply(dark, _Params(noise_sigma=0.0))
    assert np.all(out == 110)
    brighter, _ = sensor.apply(dark, _Params(noise_sigma=0.0, exposure_stops=0.5))
    assert np.all(brighter == round(110 * 2 ** 0.5))
