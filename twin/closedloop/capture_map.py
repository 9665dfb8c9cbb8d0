"""The grasp's capture range, measured in physics: success against the TCP's offset from the piece.

The fit of the error model (:mod:`twin.closedloop.fit`) needs, for each piece, how likely a grasp
and carry succeeds when the fingers come down ``(dx, dy)`` from the piece's axis (board frame).
:func:`measure_capture_map` measures it with the benchmark's own trial
(:class:`~twin.closedloop.trial.GraspRig`): the oracle belief, no error, the piece moved by
``-(dx, dy)`` from its square's centre (so the fingers come down at that offset from it and set
it down at the target's true centre), a random yaw per trial; grid points are spread
round-robin over the benchmark's squares. :class:`CaptureMap` interpolates the measured grid
bilinearly and is zero outside it.

Each grid point also records whether the piece was carried and set down upright (``carried``:
correct, or failed only by landing off the target) and where it landed from the target's
centre (``landing``). With the oracle belief that is the offset the grasp itself leaves (the
fingers centre a piece only partly), which a trial with belief errors adds to its set-down error:
:meth:`CaptureMap.placed_success` scores a set-down with it.
"""

from __future__ import annotations

import multiprocessing
from dataclasses import dataclass, replace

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
    carried: np.ndarray | None = None  # (n, n) carried and set down upright, [iy, ix]
    landing: np.ndarray | None = None  # (n, n, 2) board-frame landing offset (m); 0 if not carried
    #: Range factors along board x and y (:meth:`scaled`); (1, 1) for the map as measured.
    scale: tuple[float, float] = (1.0, 1.0)

    def _interpolate(self, field: np.ndarray, offsets: np.ndarray) -> np.ndarray:
        """Bilinear interpolation of a (n, n, ...) field at (..., 2) offsets; zero outside."""
        o = np.asarray(offsets, dtype=float) / np.asarray(self.scale)
        step = self.axis[1] - self.axis[0]
        fx = (o[..., 0] - self.axis[0]) / step
        fy = (o[..., 1] - self.axis[0]) / step
        n = len(self.axis)
        inside = (fx >= 0) & (fx <= n - 1) & (fy >= 0) & (fy <= n - 1)
        fx, fy = np.clip(fx, 0, n - 1 - 1e-9), np.clip(fy, 0, n - 1 - 1e-9)
        ix, iy = fx.astype(int), fy.astype(int)
        tx, ty = fx - ix, fy - iy
        trailing = (..., *(None,) * (field.ndim - 2))  # broadcast over the field's own axes
        tx, ty, inside = tx[trailing], ty[trailing], inside[trailing]
        f = field
        value = (f[iy, ix] * (1 - tx) * (1 - ty) + f[iy, ix + 1] * tx * (1 - ty)
                 + f[iy + 1, ix] * (1 - tx) * ty + f[iy + 1, ix + 1] * tx * ty)
        return np.where(inside, value, 0.0)

    def __call__(self, offsets: np.ndarray) -> np.ndarray:
        """Return the interpolated success at (..., 2) offsets (m); zero outside the grid."""
        return self._interpolate(self.success, offsets)

    def placed_success(self, offsets: np.ndarray, set_down_error: np.ndarray,
                       tolerance: float) -> np.ndarray:
        """Return the chance of a correct trial when the fingers come down ``offsets`` from the
        piece and the set-down is aimed ``set_down_error`` from the target's centre (both
        (..., 2), m): carried, and landing within ``tolerance`` per axis of the centre once the
        grasp's own landing offset is added. Maps without landings fall back to the success at
        the offset times the aim's own check."""
        aim = np.asarray(set_down_error, dtype=float)
        if self.carried is None or self.landing is None:
            return self(offsets) * np.all(np.abs(aim) <= tolerance, axis=-1)
        landed = aim + self._interpolate(self.landing, offsets) * np.asarray(self.scale)
        return self._interpolate(self.carried, offsets) * np.all(np.abs(landed) <= tolerance,
                                                                 axis=-1)

    def scaled(self, x: float, y: float | None = None) -> "CaptureMap":
        """Return the map of a grasp whose range is ``x`` times this one's along board x and
        ``y`` (default ``x``) along y, landings scaled alike: for the fit's question "what range
        would the paper's table need"."""
        y = x if y is None else y
        return replace(self, scale=(self.scale[0] * x, self.scale[1] * y))

    def to_dict(self) -> dict:
        data = {"piece": self.piece, "axis_mm": (self.axis * 1e3).round(3).tolist(),
                "success": self.success.tolist()}
        if self.carried is not None and self.landing is not None:
            data["carried"] = self.carried.tolist()
            data["landing_mm"] = (self.landing * 1e3).round(3).tolist()
        if self.scale != (1.0, 1.0):
            data["scale"] = list(self.scale)
        return data

    @classmethod
    def from_dict(cls, data: dict) -> "CaptureMap":
        carried = np.asarray(data["carried"]) if "carried" in data else None
        landing = np.asarray(data["landing_mm"]) * 1e-3 if "landing_mm" in data else None
        return cls(data["piece"], np.asarray(data["axis_mm"]) * 1e-3, np.asarray(data["success"]),
                   carried, landing, tuple(data.get("scale", (1.0, 1.0))))


def _measure_square(args: tuple) -> list[tuple[int, int, bool, str, tuple | None]]:
    piece, square, points, seed, speed = args
    from twin.closedloop.trial import GraspRig

    rig = GraspRig(Condition(piece, square, "centre", "-"), speed=speed, capture=False)
    out = []
    try:
        for index, (iy, ix, offset) in enumerate(points):
            result = rig.run(index, seed, ErrorModel.zero(), belief="truth",
                             piece_offset=-np.asarray(offset))
            out.append((iy, ix, result.correct, result.failure, result.final_error))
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
    n = len(axis)
    success, carried, landing = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n, 2))
    failures: dict[str, int] = {}
    for rows in results:
        for iy, ix, ok, failure, final in rows:
            success[iy, ix] = float(ok)
            if ok or failure == "misplaced":
                carried[iy, ix] = 1.0
                landing[iy, ix] = final
            if failure:
                failures[failure] = failures.get(failure, 0) + 1
    return CaptureMap(piece, axis, success, carried, landing), failures
