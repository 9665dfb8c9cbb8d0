"""The grasp's capture range, measured in physics: success against the TCP's offset from the piece.

The fit of the error model (:mod:`twin.closedloop.fit`) needs, for each piece, how likely a grasp
and carry succeeds when the fingers come down ``(dx, dy)`` from the piece's axis (board frame).
:func:`measure_capture_map` measures it with the benchmark's own trial
(:class:`~twin.closedloop.trial.GraspRig`): the oracle belief, no error, the piece moved by
``-(dx, dy)`` from its square's centre (so the fingers come down at that offset from it and set
it down at the target's true centre), a random yaw per trial; grid points are spread
round-robin over the benchmark's squares. :class:`CaptureMap` interpolates the measured grid
bilinearly and is zero outside it.
"""

from __future__ import annotations

import multiprocessing
from dataclasses import dataclass

import numpy as np

from twin import config
from twin.closedloop.error_model import ErrorModel
from twin.core.grasp_shifts import Condition


@dataclass
class CaptureMap:
    """Success rate on a grid of TCP offsets (board frame, m) for one piece."""

    piece: str
    axis: np.ndarray  # (n,) offsets along x and along y (m)
    success: np.ndarray  # (n, n) success, [iy, ix]

    def __call__(self, offsets: np.ndarray) -> np.ndarray:
        """Return the interpolated success at (..., 2) offsets (m); zero outside the grid."""
        o = np.asarray(offsets, dtype=float)
        step = self.axis[1] - self.axis[0]
        fx = (o[..., 0] - self.axis[0]) / step
        fy = (o[..., 1] - self.axis[0]) / step
        n = len(self.axis)
        inside = (fx >= 0) & (fx <= n - 1) & (fy >= 0) & (fy <= n - 1)
        fx, fy = np.clip(fx, 0, n - 1 - 1e-9), np.clip(fy, 0, n - 1 - 1e-9)
        ix, iy = fx.astype(int), fy.astype(int)
        tx, ty = fx - ix, fy - iy
        s = self.success
        value = (s[iy, ix] * (1 - tx) * (1 - ty) + s[iy, ix + 1] * tx * (1 - ty)
                 + s[iy + 1, ix] * (1 - tx) * ty + s[iy + 1, ix + 1] * tx * ty)
        return np.where(inside, value, 0.0)

    def to_dict(self) -> dict:
        return {"piece": self.piece, "axis_mm": (self.axis * 1e3).round(3).tolist(),
                "success": self.success.tolist()}

    @classmethod
    def from_dict(cls, data: dict) -> "CaptureMap":
        return cls(data["piece"], np.asarray(data["axis_mm"]) * 1e-3, np.asarray(data["success"]))


def _measure_square(args: tuple) -> list[tuple[int, int, bool, str]]:
    piece, square, points, seed, speed = args
    from twin.closedloop.trial import GraspRig

    rig = GraspRig(Condition(piece, square, "centre", "-"), speed=speed, capture=False)
    out = []
    try:
        for index, (iy, ix, offset) in enumerate(points):
            result = rig.run(index, seed, ErrorModel.zero(), belief="truth",
                             piece_offset=-np.asarray(offset))
            out.append((iy, ix, result.correct, result.failure))
    finally:
        rig.close()
    return out


def measure_capture_map(piece: str, half_width: float = 0.024, step: float = 0.003,
                        squares=config.GRASP_SQUARES, seed: int = 0, speed: float = 1.0,
                        workers: int = 1) -> tuple[CaptureMap, dict]:
    """Measure a piece's capture map (see the module); also return the failure counts."""
    axis = np.arange(-half_width, half_width + step / 2, step)
    by_square: dict[str, list] = {s: [] for s in squares}
    for iy, y in enumerate(axis):
        for ix, x in enumerate(axis):
            by_square[squares[(iy * len(axis) + ix) % len(squares)]].append((iy, ix, (x, y)))
    tasks = [(piece, s, pts, seed, speed) for s, pts in by_square.items()]
    if workers > 1:
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            results = pool.map(_measure_square, tasks)
    else:
        results = [_measure_square(t) for t in tasks]
    success = np.zeros((len(axis), len(axis)))
    failures: dict[str, int] = {}
    for rows in results:
        for iy, ix, ok, failure in rows:
            success[iy, ix] = float(ok)
            if failure:
                failures[failure] = failures.get(failure, 0) + 1
    return CaptureMap(piece, axis, success), failures
