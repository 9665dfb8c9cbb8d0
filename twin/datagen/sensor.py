"""The camera's sensor effects on a rendered image: exposure, optics blur, noise, JPEG.

In the order light meets them: automatic exposure and white balance (towards a mean level and
towards grey, within limits and partly, as cameras do) with the image's exposure and white
balance errors on top, and the response curve (one lookup table per channel), the optics' Gaussian blur (which also
smooths the renderer's aliasing), and Gaussian read noise. The noise is cut, at a per-image shift, from a fixed pattern drawn once per
data set, which keeps it cheap and makes every image depend only on its own parameters. The
image is then encoded as JPEG at the image's quality (or as PNG, losslessly).
"""

from __future__ import annotations

import cv2
import numpy as np

from twin.datagen.randomize import NOISE_MARGIN, SensorParams

#: Standard deviation of the stored noise pattern (8-bit levels) and its offset.
_BANK_SIGMA = 16.0
_BANK_OFFSET = 128.0
#: Image width the blur sigma refers to (px).
BLUR_REFERENCE_WIDTH = 1920
#: Image encodings.
FORMATS = ("jpeg", "png")
#: Mean 8-bit level the auto exposure aims at, and the range of its gain.
AUTO_EXPOSURE_TARGET = 110.0
AUTO_GAIN_RANGE = (0.6, 1.6)
#: How far the auto white balance pulls the channel means towards grey, and its gain range.
AUTO_WHITE_BALANCE = 0.6
AUTO_BALANCE_RANGE = (0.75, 1.35)


class Sensor:
    """Applies :class:`~twin.datagen.randomize.SensorParams` to images of one size.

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
    def _response_lut(params: SensorParams, auto: np.ndarray) -> np.ndarray:
        v = np.arange(256, dtype=np.float64) / 255.0
        error = 2.0 ** params.exposure_stops
        wb_bgr = params.white_balance[::-1]
        lut = [np.clip(v * error * wb * a, 0.0, 1.0) ** params.gamma for wb, a in zip(wb_bgr, auto)]
        return np.round(np.stack(lut, axis=-1) * 255.0).astype(np.uint8).reshape(1, 256, 3)

    def apply(self, bgr: np.ndarray, params: SensorParams) -> tuple[np.ndarray, list[float]]:
        """Return the image (H, W, 3) BGR uint8 as the sensor records it, and the automatic
        gains it applied (R, G, B)."""
        auto = self.auto_gains(bgr)
        out = cv2.LUT(bgr, self._response_lut(params, auto))
        sigma = params.blur_sigma * self.width / BLUR_REFERENCE_WIDTH
        if sigma > 0.05:
            out = cv2.GaussianBlur(out, (0, 0), sigma)
        dy, dx = params.noise_shift
        noise = self._bank[dy:dy + self.height, dx:dx + self.width]
        s = params.noise_sigma / _BANK_SIGMA
        return cv2.addWeighted(out, 1.0, noise, s, -_BANK_OFFSET * s), auto[::-1].round(4).tolist()


def encode_image(bgr: np.ndarray, image_format: str, jpeg_quality: int) -> bytes:
    """Encode a BGR image as JPEG (at a quality) or PNG (fast, lossless)."""
    if image_format == "jpeg":
        ok, buf = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
    elif image_format == "png":
        ok, buf = cv2.imencode(".png", bgr, [cv2.IMWRITE_PNG_COMPRESSION, 1])
    else:
        raise ValueError(f"unknown image format {image_format!r}: choose one of {FORMATS}")
    if not ok:
        raise RuntimeError(f"OpenCV could not encode the image as {image_format}")
    return buf.tobytes()


def encode_labels(labels: np.ndarray) -> bytes:
    """Encode a uint8 label map as PNG (run-length strategy: fast and small)."""
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(labels),
                           [cv2.IMWRITE_PNG_COMPRESSION, 1, cv2.IMWRITE_PNG_STRATEGY,
                            cv2.IMWRITE_PNG_STRATEGY_RLE])
    if not ok:
        raise RuntimeError("OpenCV could not encode the label map")
    return buf.tobytes()


def encode_depth(depth_m: np.ndarray) -> bytes:
    """Encode a depth map (m) as a 16-bit PNG in millimetres (0: nothing within 65 m)."""
    mm = np.clip(np.round(np.asarray(depth_m) * 1000.0), 0, 65535).astype(np.uint16)
    ok, buf = cv2.imencode(".png", np.ascontiguousarray(mm), [cv2.IMWRITE_PNG_COMPRESSION, 1])
    if not ok:
        raise RuntimeError("OpenCV could not encode the depth map")
    return buf.tobytes()


def decode_image(blob: bytes | np.ndarray, flags: int = cv2.IMREAD_UNCHANGED) -> np.ndarray:
    """Decode an encoded image (JPEG / PNG bytes) with OpenCV."""
    buf = np.frombuffer(blob, np.uint8) if isinstance(blob, bytes) else np.asarray(blob, np.uint8)
    img = cv2.imdecode(buf, flags)
    if img is None:
        raise ValueError("cannot decode the stored image")
    return img
