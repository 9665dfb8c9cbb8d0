"""Fit the error model to the paper's Table 3 (twin.closedloop.fit): maps, samples, grid search.

1. Capture maps of the pawn and the king in physics (:mod:`twin.closedloop.capture_map`): a
   17 x 17 grid of TCP offsets, +-24 mm in 3 mm steps, one trial each, spread over the four
   squares. Saved to ``benchmarks/results/grasp_capture_map.json`` and reused unless
   ``--remeasure`` (about 15 minutes on two cores).
2. Belief samples through the real localization (``--samples``, default 300; saved to
   ``benchmarks/results/grasp_belief_samples.json`` and reused unless ``--remeasure``).
3. The grid search: systematic board-plane offset ``bx`` -16..4 mm and ``by`` -24..2 mm in 1 mm
   steps, random spread ``sigma`` in {0.5, 1, 1.5, 2, 3, 4, 5, 6} mm, with the paper's compensation.

Writes ``benchmarks/results/grasp_fit.json``: the fitted values, the grid, the predicted table
beside the paper's with each column's binomial (Jeffreys 95 %) interval, and the residuals. The
fitted values go into ``twin/config.py`` by hand (they are printed); ``benchmarks/grasp.py``
then checks them in physics.

``--scale-study`` asks what the fit cannot answer: the same search (2 mm steps) with the king's
capture map scaled by each of :data:`KING_SCALES` (a king the fingers take over that fraction of
the twin's range) and the pawn's along board y, across the fingers, by each of
:data:`PAWN_Y_SCALES`, writing ``benchmarks/results/grasp_fit_scale.json``: how many of the
fourteen columns each pair can bring within the paper's spread (13 minutes on two cores).

Run: ``python benchmarks/grasp_fit.py [--remeasure] [--workers 2] [--scale-study]``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import twin  # noqa: F401  (sets MUJOCO_GL before MuJoCo is imported)
from twin import config
from twin.closedloop.capture_map import CaptureMap, measure_capture_map
from twin.closedloop.error_model import ErrorModel
from twin.closedloop.fit import FIT_COLUMNS, belief_samples, grid_search, paper_interval
from twin.files import write_json_atomic
from twin.machine import machine_info

RESULTS = Path(__file__).resolve().parent / "results"
MAPS = RESULTS / "grasp_capture_map.json"
SAMPLES = RESULTS / "grasp_belief_samples.json"
OUT = RESULTS / "grasp_fit.json"
SCALE_OUT = RESULTS / "grasp_fit_scale.json"
KING_SCALES = (0.4, 0.5, 0.6, 0.8, 1.0)
PAWN_Y_SCALES = (0.6, 0.8, 1.0)
BX_MM = np.arange(-16, 5, 1.0)
BY_MM = np.arange(-24, 3, 1.0)
SIGMA_MM = (0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0)


def load_or_measure_maps(remeasure: bool, workers: int) -> dict[str, CaptureMap]:
    if MAPS.exists() and not remeasure:
        data = json.loads(MAPS.read_text())
        return {p: CaptureMap.from_dict(d) for p, d in data["maps"].items()}
    maps, record = {}, {}
    for piece in config.GRASP_PIECES:
        start = time.perf_counter()
        cmap, failures = measure_capture_map(piece, workers=workers)
        maps[piece] = cmap
        record[piece] = {**cmap.to_dict(), "failures": failures,
                         "wall_s": round(time.perf_counter() - start, 1)}
        print(f"{piece}: capture map in {record[piece]['wall_s']} s, failures {failures}",
              flush=True)
    write_json_atomic(MAPS, {"benchmark": "grasp_capture_map", "machine": machine_info(),
                             "grid": "+-24 mm, 3 mm steps, one trial per point",
                             "maps": record})
    return maps


def column_rows(table: dict) -> dict:
    """Each piece's and column's prediction beside the paper's figure and spread."""
    rows = {}
    for piece in table:
        rows[piece] = {}
        for column in FIT_COLUMNS:
            lo, hi = paper_interval(piece, column)
            twin_value = table[piece][column]
            rows[piece][column] = {"paper": config.PAPER_TABLE3[piece][column],
                                   "twin_predicted": round(twin_value, 3),
                                   "residual": round(
                                       twin_value - config.PAPER_TABLE3[piece][column], 3),
                                   "paper_interval_95": [round(lo, 3), round(hi, 3)],
                                   "within": lo <= twin_value <= hi}
    return rows


def _scaled_search(args: tuple) -> dict:
    maps, samples, king, pawn_y = args
    maps = {"pawn": maps["pawn"].scaled(1.0, pawn_y), "king": maps["king"].scaled(king)}
    found = grid_search(maps, samples, BX_MM[::2], BY_MM[::2], SIGMA_MM)
    rows = column_rows(found["predicted"]["table"])
    return {"king_scale": king, "pawn_y_scale": pawn_y,
            "bias_board_mm": [float(v) for v in found["bias_board_mm"]],
            "sigma_mm": found["sigma_mm"], "loss": round(found["loss"], 3),
            "within": sum(c["within"] for r in rows.values() for c in r.values()),
            "outside": [f"{p} {c}" for p, r in rows.items() for c, v in r.items()
                        if not v["within"]],
            "columns": rows}


def scale_study(maps: dict[str, CaptureMap], samples: dict, workers: int) -> int:
    """Refit with the pieces' capture ranges scaled (see the module); write SCALE_OUT."""
    import multiprocessing

    start = time.perf_counter()
    tasks = [(maps, samples, k, p) for p in PAWN_Y_SCALES for k in KING_SCALES]
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        points = pool.map(_scaled_search, tasks)
    for point in points:
        print(f"king range x{point['king_scale']}, pawn's across the fingers "
              f"x{point['pawn_y_scale']}: {point['within']} of 14 within, "
              f"b {point['bias_board_mm']} mm, sigma {point['sigma_mm']} mm, "
              f"outside: {', '.join(point['outside']) or 'none'}", flush=True)
    write_json_atomic(SCALE_OUT, {
        "benchmark": "grasp_fit_scale", "machine": machine_info(),
        "what": "the fit's search (2 mm steps) with the king's capture map scaled and the "
                "pawn's scaled along board y: the ranges the paper's table would need",
        "wall_s": round(time.perf_counter() - start, 1), "points": points})
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--remeasure", action="store_true")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--samples", type=int, default=300)
    parser.add_argument("--scale-study", action="store_true",
                        help="refit with the pieces' capture ranges scaled (see the docstring)")
    args = parser.parse_args(argv)
    maps = load_or_measure_maps(args.remeasure, args.workers)
    start = time.perf_counter()
    if SAMPLES.exists() and not args.remeasure:
        samples = {k: np.asarray(v) for k, v in json.loads(SAMPLES.read_text())["mm"].items()}
        samples = {k: v * 1e-3 for k, v in samples.items()}
    else:
        samples = belief_samples(ErrorModel(), list(config.GRASP_SQUARES), args.samples)
        write_json_atomic(SAMPLES, {
            "what": "board-frame belief error (mm) at each square's centre plus the arm's error, "
                    "over draws of the error model without the fitted hand-eye translation",
            "error_model": ErrorModel().to_dict(),
            "mm": {k: (v * 1e3).round(4).tolist() for k, v in samples.items()}}, indent=None)
    sample_s = time.perf_counter() - start
    if args.scale_study:
        return scale_study(maps, samples, args.workers)
    start = time.perf_counter()
    found = grid_search(maps, samples, BX_MM, BY_MM, SIGMA_MM)
    search_s = time.perf_counter() - start
    rows = column_rows(found["predicted"]["table"])
    bx, by = found["bias_board_mm"]
    result = {
        "benchmark": "grasp_fit", "machine": machine_info(),
        "fitted": {"HAND_EYE_BIAS_BOARD_PLANE_mm": [bx, by],
                   "HAND_EYE_TRANSLATION_SIGMA_mm": found["sigma_mm"],
                   "net_offset_with_compensation_mm": [
                       bx + config.SYSTEM_ERROR_COMPENSATION[0] * 1e3,
                       by + config.SYSTEM_ERROR_COMPENSATION[1] * 1e3]},
        "loss": found["loss"],
        "search": {"bx_mm": BX_MM.tolist(), "by_mm": BY_MM.tolist(), "sigma_mm": list(SIGMA_MM),
                   "points": len(found["points"]), "belief_samples": args.samples,
                   "compensation_mm": [v * 1e3 for v in config.SYSTEM_ERROR_COMPENSATION],
                   "fixed_sources": {k: v for k, v in ErrorModel().to_dict().items()
                                     if not k.startswith("hand_eye_bias")
                                     and k != "hand_eye_translation_sigma"}},
        "columns": rows,
        "all_within": all(c["within"] for r in rows.values() for c in r.values()),
        "predicted_trial_success": found["predicted"]["trial_success"],
        "loss_by_sigma": {str(s): min(p["loss"] for p in found["points"] if p["sigma_mm"] == s)
                          for s in SIGMA_MM},
        "time_s": {"belief_samples": round(sample_s, 1), "search": round(search_s, 1)},
    }
    write_json_atomic(OUT, result)
    print(json.dumps(result["fitted"]), f"loss {found['loss']:.2f}")
    for piece, r in rows.items():
        print(piece, {c: (v["paper"], v["twin_predicted"], v["within"]) for c, v in r.items()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
