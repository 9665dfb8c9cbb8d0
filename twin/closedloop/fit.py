"""Fit the error model to the paper's Table 3: a documented grid search, not hand-tuning.

Three parameters are fitted: the systematic hand-eye translation error, as the board-plane offset
``(bx, by)`` it gives the localized board (:data:`twin.config.HAND_EYE_BIAS_BOARD_PLANE`), and the
random part of the hand-eye translation across the optical axis (``sigma``,
:data:`twin.config.HAND_EYE_TRANSLATION_SIGMA`). Every other source keeps its configured value.

The search predicts each condition's success without running physics per candidate:

1. **Belief samples** (:func:`belief_samples`): for each square, the robot's belief error at the
   square's centre (plus its arm error) over many draws of the error model *without* the fitted
   part, through the real localization pipeline (:mod:`twin.closedloop.belief`). A camera
   translation moves every marker, hence the fitted board, by the same world vector, so the fitted
   part adds ``(bx, by) + sigma * z`` exactly (z standard normal in the plane).
2. **Capture maps** (:mod:`twin.closedloop.capture_map`): success against the TCP's offset from
   the piece, measured in physics.
3. A condition's trial success ``p`` is the mean, over the samples, of whether the piece is
   carried from the grasp offset ``belief + compensation - shift`` and lands within
   :data:`~twin.core.motion_config.PLACE_TOLERANCE` of the target per axis: the set-down's aim
   (the belief error at the target, about the one at the source, plus the compensation) plus
   the offset that grasp leaves the piece in the fingers, both from the map
   (:meth:`~twin.closedloop.capture_map.CaptureMap.placed_success`); the condition succeeds
   (accurate or remedied) with ``P(Binomial(10, p) >= 8)``; each Table 3 column
   is the mean of its conditions.
4. The loss is the binomial negative log-likelihood of the paper's count in each column
   (centre, halfway, edge, left, right, up, down; the "shifted" column is their union), summed
   over both pieces; the grid's best point is the fit.

The fit is then checked with the full benchmark in physics (``benchmarks/grasp.py``).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import numpy as np
from scipy.stats import beta, binom

from twin import config
from twin.closedloop.capture_map import CaptureMap
from twin.closedloop.error_model import ErrorModel
from twin.core import motion_config
from twin.core.grasp_shifts import Condition, conditions

#: The Table 3 columns the loss uses (the "shifted" column is their union).
FIT_COLUMNS = ("centre", "halfway", "edge", "left", "right", "up", "down")


def belief_samples(model: ErrorModel, squares, count: int, seed: int = 0,
                   piece: str = "pawn") -> dict[str, np.ndarray]:
    """Return, per square, ``count`` board-frame (dx, dy) belief errors (m) without the fitted part.

    Each sample is one draw of ``model`` with the hand-eye translation set to zero, localized
    through the real pipeline from the clean hover capture of a scene with the piece on the
    first square (the markers do not see the piece); the error is the believed centre less the
    true one, plus the arm's positioning error at the board.
    """
    from twin.closedloop.belief import localize_belief
    from twin.closedloop.trial import GraspRig
    import chess

    from twin.board_geometry import square_centre_world
    from twin.perception.localization_scene import true_board_pose

    rig = GraspRig(Condition(piece, squares[0], "centre", "-"))
    base = replace(model, hand_eye_bias_board=(0.0, 0.0), hand_eye_translation_sigma=0.0)
    rng = np.random.default_rng(seed)
    truth = true_board_pose(rig.scene)
    out = {s: np.zeros((count, 2)) for s in squares}
    try:
        for i in range(count):
            draw = base.draw(rng, rig.R_hover)
            pose = localize_belief(rig.capture, draw, rng).board_pose
            for s in squares:
                sq = chess.parse_square(s)
                err = square_centre_world(sq, pose)[:2] - square_centre_world(sq, truth)[:2]
                out[s][i] = err + np.asarray(draw.arm_board[:2])
    finally:
        rig.close()
    return out


def predict_table(maps: dict[str, CaptureMap], samples: dict[str, np.ndarray],
                  bias: tuple[float, float], sigma: float, compensation=(0.0, 0.0),
                  trials: int = config.GRASP_TRIALS, seed: int = 1) -> dict:
    """Return the predicted Table 3 (per piece and column: fraction of conditions succeeding),
    and each condition's predicted trial success."""
    rng = np.random.default_rng(seed)
    n = len(next(iter(samples.values())))
    z = rng.standard_normal((n, 2))
    offset = np.asarray(bias) + np.asarray(compensation) + sigma * z
    needed = math.ceil(trials * config.GRASP_REMEDIED / config.GRASP_TRIALS)
    table, per_condition = {}, {}
    for piece, cmap in maps.items():
        conds = conditions([piece], list(samples), list(config.GRASP_SHIFTS),
                           list(config.GRASP_DIRECTIONS))
        groups: dict[str, list[float]] = {c: [] for c in FIT_COLUMNS}
        for cond in conds:
            error = samples[cond.square] + offset
            p = float(cmap.placed_success(error - cond.offset(), error,
                                          motion_config.PLACE_TOLERANCE).mean())
            q = float(binom.sf(needed - 1, trials, p))
            per_condition[cond.key] = p
            if cond.direction == "-":
                groups["centre"].append(q)
                continue
            groups[str(cond.shift)].append(q)
            groups[cond.direction].append(q)
        table[piece] = {k: float(np.mean(v)) for k, v in groups.items() if v}
    return {"table": table, "trial_success": per_condition}


def loss(table: dict) -> float:
    """Return the binomial negative log-likelihood of the paper's Table 3 counts."""
    total = 0.0
    for piece, columns in table.items():
        for column in FIT_COLUMNS:
            n = config.PAPER_TABLE3_N[column]
            k = round(config.PAPER_TABLE3[piece][column] * n)
            q = min(max(columns[column], 1e-6), 1 - 1e-6)
            total -= float(binom.logpmf(k, n, q))
    return total


def paper_interval(piece: str, column: str, level: float = 0.95) -> tuple[float, float]:
    """Return the Jeffreys interval of the paper's fraction (its binomial spread)."""
    n = config.PAPER_TABLE3_N[column]
    k = round(config.PAPER_TABLE3[piece][column] * n)
    a = (1 - level) / 2
    lo = 0.0 if k == 0 else float(beta.ppf(a, k + 0.5, n - k + 0.5))
    hi = 1.0 if k == n else float(beta.ppf(1 - a, k + 0.5, n - k + 0.5))
    return lo, hi


def grid_search(maps: dict[str, CaptureMap], samples: dict[str, np.ndarray],
                bx_mm, by_mm, sigma_mm, compensation=config.SYSTEM_ERROR_COMPENSATION) -> dict:
    """Search the grid; return the best point, its predicted table and every point's loss."""
    points = []
    best = None
    for bx, by, s in itertools.product(bx_mm, by_mm, sigma_mm):
        pred = predict_table(maps, samples, (bx * 1e-3, by * 1e-3), s * 1e-3, compensation)
        value = loss(pred["table"])
        points.append({"bx_mm": bx, "by_mm": by, "sigma_mm": s, "loss": value})
        if best is None or value < best[0]:
            best = (value, bx, by, s, pred)
    value, bx, by, s, pred = best
    return {"bias_board_mm": [bx, by], "sigma_mm": s, "loss": value, "predicted": pred,
            "points": points}
