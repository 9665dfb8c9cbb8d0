"""The camera's sensor, in one place: exposure, response curve, optics blur and noise.

Two captures of the twin go through it, each with its own parameters passed in:

* The robot's own captures (localization, :mod:`twin.perception.pipeline`):
  :func:`auto_exposure` meters a view on small previews and scales the scene's lights
  (:class:`twin.scenes.lights.SceneLights`) until its highlights do not clip, and
  :func:`add_noise` adds fresh Gaussian noise to every capture.
* The data generator's images (:mod:`twin.datagen.sample`, :mod:`twin.datagen.real_render`):
  :class:`Sensor` applies, in the order light meets them, automatic exposure and white balance
  (towards a mean level and towards grey, within limits and partly, as cameras do) with the
  image's exposure and white-balance errors on top, and the response curve (one lookup table per
  channel), the optics' Gaussian blur (which also smooths the renderer's aliasing), and Gaussian
  read noise. The noise is cut, at a per-image shift, from a fixed pattern drawn once per data
  set, which keeps it cheap and makes every image depend only on its own parameters.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, Sequence

import cv2
import numpy as np

from twin import config

if TYPE_CHECKING:
    from twin.scenes.lights import SceneLights
    from twin.scenes.render import SceneRenderer

# ---------------------------------------------------------------------------------------------
# The robot's captures: auto exposure through the lights, fresh noise
# ---------------------------------------------------------------------------------------------
#: Auto exposure: the brightest pixels (this percentile of the gray image) are brought to this
#: level, a little below white, so that the white quiet zones of the markers do not clip.
AE_PERCENTILE = 99.9
AE_TARGET = 230.0
#: Size of the preview images auto exposure meters on.
AE_PREVIEW = (480, 270)


def add_noise(image: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Return a uint8 image with Gaussian noise of ``sigma`` gray levels (rounded, clipped)."""
    if sigma <= 0:
        return image
    noisy = image.astype(np.float32) + rng.standard_normal(image.shape, dtype=np.float32) * sigma
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


def _gray(image: np.ndarray) -> np.ndarray:
    return image[..., 0] * 0.299 + image[..., 1] * 0.587 + image[..., 2] * 0.114


def auto_exposure(
    renderer: "SceneRenderer",
    view: str,
    lights: "SceneLights",
    target: float = AE_TARGET,
    percentile: float = AE_PERCENTILE,
    preview: tuple[int, int] = AE_PREVIEW,
    max_steps: int = 8,
) -> float:
    """Meter a view on small previews and return the exposure that brings its highlights to target.

    Like a camera's auto exposure: while the preview clips, the exposure is cut; once it does not,
    one proportional step (the shading is linear in the lights) sets the ``percentile`` of the
    gray image to ``target``. The exposure is left set on ``lights``.

    Clipped white around the markers biases their sub-pixel edges inwards, which makes every
    marker look farther away and the board centimetres lower: hence the target below white.

    Returns:
        The exposure (the scale of every light), between 0.02 and 4.
    """
    exposure = 1.0
    for _ in range(max_steps):
        lights.set_exposure(exposure)
        level = float(np.percentile(_gray(renderer.render(view, *preview)), percentile))
        if level >= 254.0:
            new = exposure * 0.6
        else:
            new = exposure * target / max(level, 1.0)
        new = float(np.clip(new, 0.02, 4.0))
        done = abs(new / exposure - 1.0) < 0.02
        exposure = new
        if done:
            break
    lights.set_exposure(exposure)
    return exposure


# ---------------------------------------------------------------------------------------------
# The data generator's images: automatic gains, response curve, blur, noise pattern
# ---------------------------------------------------------------------------------------------
#: Largest shift (px) of the noise pattern: it is this much larger than the image.
NOISE_MARGIN = 64
#: Standard deviation of the stored noise pattern (8-bit levels) and its offset.
_BANK_SIGMA = 16.0
_BANK_OFFSET = 128.0
#: Image width the blur sigma refers to (px): the camera's.
BLUR_REFERENCE_WIDTH = config.CAMERA_WIDTH
#: Mean 8-bit level the auto exposure aims at, and the range of its gain.
AUTO_EXPOSURE_TARGET = 110.0
AUTO_GAIN_RANGE = (0.6, 1.6)
#: How far the auto white balance pulls the channel means towards grey, and its gain range.
AUTO_WHITE_BALANCE = 0.6
AUTO_BALANCE_RANGE = (0.75, 1.35)


class SensorSettings(Protocol):
    """What :meth:`Sensor.apply` reads of an image's sensor parameters (e.g. the data
    generator's :class:`twin.datagen.randomize.SensorParams`)."""

    exposure_stops: float
    gamma: float
    white_balance: Sequence[float]
    blur_sigma: float
    noise_sigma: float
    noise_shift: Sequence[int]
    sharpen: float
    downscale: float


class Sensor:
    """Applies sensor parameters (:class:`SensorSettings`) to images of one size.

    Args:
        width: Image width (px).
        height: Image height (px).
        seed: Seed of the noise pattern (the data set's seed).
    """

    def __init__(self, width: int, height: int, seed: int):
        rng = np.random.default_rng([seed, 0x7015E])
        shape = (height + NOISE_MARGIN, width + NOISE_MARGIN, 3)
        bank = rng.standard_normal(shape, dtype=np.float32) * _BANK_SIGMA + _BANK_OFFSET
        self._bank = np.clip(np.round(bank), 0, 255).astype(np.uint8)
        self.width, self.height = width, height

    @staticmethod
    def auto_gains(bgr: np.ndarray) -> np.ndarray:
        """Return the auto exposure and white balance gains (B, G, R) for a rendered image.

        The exposure brings the mean level to :data:`AUTO_EXPOSURE_TARGET`; the white balance
        pulls the channel means :data:`AUTO_WHITE_BALANCE` of the way towards grey (grey world),
        as a camera's automatic modes do, imperfectly.
        """
        small = cv2.resize(bgr, (bgr.shape[1] // 8, bgr.shape[0] // 8), interpolation=cv2.INTER_AREA)
        means = np.maximum(small.reshape(-1, 3).mean(axis=0), 1.0)
        exposure = np.clip(AUTO_EXPOSURE_TARGET / means.mean(), *AUTO_GAIN_RANGE)
        balance = np.clip((means.mean() / means) ** AUTO_WHITE_BALANCE, *AUTO_BALANCE_RANGE)
        return exposure * balance

    @staticmethod
    def response_lut(params: SensorSettings, auto: np.ndarray) -> np.ndarray:
        """Return the (1, 256, 3) lookup table of the response: gains, exposure error, gamma."""
        v = np.arange(256, dtype=np.float64) / 255.0
        error = 2.0 ** params.exposure_stops
        wb_bgr = params.white_balance[::-1]
        lut = [np.clip(v * error * wb * a, 0.0, 1.0) ** params.gamma for wb, a in zip(wb_bgr, auto)]
        return np.round(np.stack(lut, axis=-1) * 255.0).astype(np.uint8).reshape(1, 256, 3)

    def apply(self, bgr: np.ndarray, params: SensorSettings) -> tuple[np.ndarray, list[float]]:
        """Return the image (H, W, 3) BGR uint8 as the sensor records it, and the automatic
        gains it applied (R, G, B)."""
        auto = self.auto_gains(bgr)
        out = cv2.LUT(bgr, self.response_lut(params, auto))
        sigma = params.blur_sigma * self.width / BLUR_REFERENCE_WIDTH
        if sigma > 0.05:
            out = cv2.GaussianBlur(out, (0, 0), sigma)
        dy, dx = params.noise_shift
        noise = self._bank[dy:dy + self.height, dx:dx + self.width]
        s = params.noise_sigma / _BANK_SIGMA
        out = cv2.addWeighted(out, 1.0, noise, s, -_BANK_OFFSET * s)
        return (phone_processing(out, params.sharpen, params.downscale),
                auto[::-1].round(4).tolist())


def phone_processing(bgr: np.ndarray, sharpen: float = 0.0, downscale: float = 1.0) -> np.ndarray:
    """Return an image as a phone's processing leaves it: sharpened, then downscaled.

    Args:
        bgr: (H, W, 3) uint8 image.
        sharpen: Unsharp-mask amount (0: none): the image plus ``sharpen`` times its difference
            from a 1.5 px blur of it, as phones sharpen their demosaiced images.
        downscale: The image shrunk to this fraction of its size (area average) and brought back
            (bilinear), as a phone's or a messenger's resizing leaves it (1: none).
    """
    out = bgr
    if sharpen > 0:
        blurred = cv2.GaussianBlur(out, (0, 0), 1.5)
        out = cv2.addWeighted(out, 1.0 + sharpen, blurred, -sharpen, 0.0)
    if downscale < 1:
        h, w = out.shape[:2]
        small = cv2.resize(out, (max(1, round(w * downscale)), max(1, round(h * downscale))),
                           interpolation=cv2.INTER_AREA)
        out = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    return out
