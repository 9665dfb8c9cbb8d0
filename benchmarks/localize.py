"""Benchmark of board localization: error against ground truth over randomized scenes.

Over N randomized scenes (board placement within a few cm and degrees of the default, lighting
intensities, directions and positions, sensor noise and light flicker per capture, piece jitter),
the board is localized from K captures of the hover view as the robot does. Reports the mean and
max square-centre error in mm and the time per localization, then the error against an injected
hand-eye calibration error (random directions, fixed magnitudes) and against extra noise on the
detected marker corners (both from the same captures; "refused" counts the fits that the default
consistency checks reject, the error is then that of a fit with loose tolerances). Writes
``benchmarks/results/localize.json`` and the hand-eye curve beside it,
``benchmarks/results/localize_hand_eye.png`` (:func:`twin.perception.plots.draw_hand_eye`).

Run: ``python benchmarks/localize.py`` (about 5 minutes on two CPU cores with software EGL);
``python benchmarks/localize.py --plot-only`` draws the picture from the JSON already written.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import twin  # noqa: F401  (sets MUJOCO_GL before MuJoCo is imported)
from twin import config
from twin.errors import TwinError
from twin.perception.hand_eye import HandEyeError
from twin.perception.localization_errors import SquareErrors, pose_dict, square_errors
from twin.perception.localization_scene import (DEFAULT_MAX_SHIFT, DEFAULT_MAX_YAW_DEG,
                                                LOCALIZATION_VIEW, CameraSettings,
                                                build_localization_scene, randomize_lighting,
                                                randomized_board_pose, seed_streams)
from twin.perception.localize import add_pixel_noise
from twin.perception.plots import draw_hand_eye
from twin.perception.pipeline import localize_detections, localize_in_scene

#: Targets of the issue, without injected calibration error.
TARGET_MEAN_MM = 1.0
TARGET_MAX_MM = 3.0
#: Injected hand-eye errors: (translation mm, rotation deg).
HAND_EYE_LEVELS = (
    (0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (5.0, 0.0), (10.0, 0.0),
    (0.0, 0.25), (0.0, 0.5), (0.0, 1.0),
)
#: Injected corner noise levels (px).
CORNER_NOISE_LEVELS = (0.0, 0.25, 0.5, 1.0, 2.0)
#: Tolerances of the fits on the curves (1 m, 1 m): so loose that every injected error gives a fit to
#: measure (the default tolerances refuse markers that look tilted or out of scale; the curves
#: count those refusals).
CURVE_TOLERANCES = {"distance_tol": 1.0, "height_tol": 1.0, "rms_tol_mm": 1000.0}
DEFAULT_OUT = Path(__file__).resolve().parent / "results" / "localize.json"


def machine_info() -> dict:
    """Return the machine (:func:`twin.machine.machine_info`) and the library versions."""
    import cv2
    import mujoco

    from twin.machine import machine_info as machine

    return {**machine(), "mujoco": mujoco.__version__, "opencv": cv2.__version__,
            "numpy": np.__version__}


def _stats(values: list[float]) -> dict:
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return {"n": 0}
    return {"n": int(a.size), "mean": float(a.mean()), "median": float(np.median(a)),
            "max": float(a.max()), "min": float(a.min())}


def _summary(errors: list[SquareErrors]) -> dict:
    """Mean of the per-scene mean errors, max of the per-scene max errors, and their parts."""
    if not errors:
        return {"scenes": 0}
    return {
        "scenes": len(errors),
        "mean_mm": float(np.mean([e.mean_mm for e in errors])),
        "max_mm": float(np.max([e.max_mm for e in errors])),
        "xy_mean_mm": float(np.mean([e.xy_mm.mean() for e in errors])),
        "xy_max_mm": float(np.max([e.xy_mm.max() for e in errors])),
        "z_mean_mm": float(np.mean([e.z_mm for e in errors])),
        "z_abs_max_mm": float(np.max([abs(e.z_mm) for e in errors])),
    }


def _curve_fit(detections, K, T):
    """Fit with the default tolerances; None if they refuse (inconsistent markers)."""
    try:
        return localize_detections(detections, K, T)
    except TwinError:
        return None


def run_benchmark(
    scenes: int = 50,
    captures: int = config.LOCALIZATION_CAPTURES,
    camera: CameraSettings = CameraSettings(),
    seed: int = 0,
    fen: str = "startpos",
    progress: bool = True,
) -> dict:
    """Run the benchmark and return its results (see the module docstring)."""
    from twin.scenes.render import SceneRenderer, extrinsics, intrinsics

    base_errors: list[SquareErrors] = []
    curve_errors: dict[tuple[float, float], list[SquareErrors]] = {
        lv: [] for lv in HAND_EYE_LEVELS
    }
    noise_errors: dict[float, list[SquareErrors]] = {lv: [] for lv in CORNER_NOISE_LEVELS}
    curve_failures: dict[tuple[float, float], int] = {lv: 0 for lv in HAND_EYE_LEVELS}
    noise_failures: dict[float, int] = {lv: 0 for lv in CORNER_NOISE_LEVELS}
    per_scene, failures = [], []
    t_build, t_render, t_localize = [], [], []
    t_all = time.perf_counter()
    for i in range(scenes):
        place_rng, light_rng, noise_rng, he_rng = seed_streams(seed * 100_003 + i, 4)
        pose = randomized_board_pose(place_rng)
        t0 = time.perf_counter()
        scene = build_localization_scene(fen, board_pose=pose, seed=seed * 100_003 + i,
                                         camera=camera)
        t_build.append(time.perf_counter() - t0)
        randomize_lighting(scene, light_rng)
        renderer = SceneRenderer(scene)
        try:
            result = localize_in_scene(scene, captures=captures, camera=camera,
                                       rng=noise_rng, renderer=renderer)
        except TwinError as exc:
            failures.append({"scene": i, "error": type(exc).__name__, "message": str(exc)})
            if progress:
                print(f"scene {i:3d}: {type(exc).__name__}: {exc}", flush=True)
            continue
        finally:
            renderer.close()
        t_render.append(result.timings_s["render"])
        t_localize.append(result.timings_s["localize"])
        base_errors.append(result.errors)
        per_scene.append({"scene": i, **pose_dict(pose),
                          "exposure": result.exposure, **result.errors.to_dict()})
        K = intrinsics(scene, LOCALIZATION_VIEW, camera.width, camera.height).matrix()
        T = extrinsics(scene, LOCALIZATION_VIEW)
        for level in HAND_EYE_LEVELS:
            T_believed = HandEyeError.random(*level, he_rng).apply(T)
            fit = _curve_fit(result.detections, K, T_believed)
            if fit is None:
                curve_failures[level] += 1
                fit = localize_detections(result.detections, K, T_believed,
                                          **CURVE_TOLERANCES)
            curve_errors[level].append(square_errors(fit, result.true_pose))
        for sigma in CORNER_NOISE_LEVELS:
            noisy = [add_pixel_noise(d, sigma, noise_rng)
                     for d in result.detections]
            fit = _curve_fit(noisy, K, T)
            if fit is None:
                noise_failures[sigma] += 1
                fit = localize_detections(noisy, K, T, **CURVE_TOLERANCES)
            noise_errors[sigma].append(square_errors(fit, result.true_pose))
        if progress:
            e = result.errors
            print(f"scene {i:3d}: mean {e.mean_mm:5.2f} mm  max {e.max_mm:5.2f} mm  "
                  f"(xy {e.xy_mm.mean():.2f}, z {e.z_mm:+.2f})  exposure {result.exposure:.2f}  "
                  f"render {result.timings_s['render']:.1f} s  "
                  f"localize {result.timings_s['localize']:.2f} s", flush=True)

    summary = _summary(base_errors)
    return {
        "benchmark": "localize",
        "machine": machine_info(),
        "settings": {
            "scenes": scenes,
            "captures": captures,
            "fen": fen,
            "seed": seed,
            "view": LOCALIZATION_VIEW,
            "camera": {
                "width": camera.width,
                "height": camera.height,
                "sensor_noise_levels": camera.sensor_noise,
                "light_jitter": camera.light_jitter,
                "auto_exposure": camera.auto_exposure,
            },
            "board_placement": {"max_shift_mm": DEFAULT_MAX_SHIFT * 1e3,
                                "max_yaw_deg": DEFAULT_MAX_YAW_DEG},
            "lighting": "each light x U(0.6, 1.4), direction +-15 deg, position +-15 cm",
            "curve_tolerances": CURVE_TOLERANCES,
        },
        "square_centre_error": summary,
        "target": {
            "mean_mm": TARGET_MEAN_MM,
            "max_mm": TARGET_MAX_MM,
            # over the scenes that localized; a refused scene (e.g. a marker hidden by the
            # gripper's finger) is listed under "failures"
            "met": bool(base_errors)
            and summary["mean_mm"] < TARGET_MEAN_MM and summary["max_mm"] < TARGET_MAX_MM,
            "failures": len(failures),
        },
        "time_s": {
            "localize_per_run": _stats(t_localize),
            "render_per_run": _stats(t_render),
            "build_per_scene": _stats(t_build),
            "total": time.perf_counter() - t_all,
        },
        "failures": failures,
        "hand_eye_curve": [
            {"translation_mm": t, "rotation_deg": r, "refused": curve_failures[(t, r)],
             **_summary(curve_errors[(t, r)])}
            for t, r in HAND_EYE_LEVELS
        ],
        "corner_noise_curve": [
            {"sigma_px": s, "refused": noise_failures[s], **_summary(noise_errors[s])}
            for s in CORNER_NOISE_LEVELS
        ],
        "per_scene": per_scene,
    }


def _curve_cell(row: dict) -> str:
    cell = f"{row['mean_mm']:6.2f} / {row['max_mm']:6.2f}" if row.get("scenes") else "     - /      -"
    if row["refused"]:
        cell += f"  ({row['refused']} of {row['scenes']} refused by the default checks)"
    return cell


def print_results(results: dict) -> None:
    """Print the headline figures and the curves."""
    s, t = results["square_centre_error"], results["time_s"]
    print()
    print(f"{s.get('scenes', 0)} scenes, {len(results['failures'])} failures")
    if s.get("scenes"):
        print(f"square-centre error: mean {s['mean_mm']:.2f} mm, max {s['max_mm']:.2f} mm "
              f"(xy mean {s['xy_mean_mm']:.2f}, max {s['xy_max_mm']:.2f}; "
              f"z mean {s['z_mean_mm']:+.2f}, |z| max {s['z_abs_max_mm']:.2f})")
        tgt = results["target"]
        print(f"target mean < {tgt['mean_mm']} mm, max < {tgt['max_mm']} mm: "
              f"{'met' if tgt['met'] else 'NOT met'} (over the {s['scenes']} localized scenes)")
    for f in results["failures"]:
        print(f"  scene {f['scene']}: {f['error']}: {f['message']}")
        print(f"time per localization {t['localize_per_run']['mean']:.3f} s "
              f"(render of the captures {t['render_per_run']['mean']:.2f} s, "
              f"scene build {t['build_per_scene']['mean']:.2f} s)")
    print("\nhand-eye error      -> square-centre error (mean / max, mm)")
    for row in results["hand_eye_curve"]:
        head = f"  {row['translation_mm']:5.1f} mm {row['rotation_deg']:5.2f} deg -> "
        print(head + _curve_cell(row))
    print("corner noise        -> square-centre error (mean / max, mm)")
    for row in results["corner_noise_curve"]:
        print(f"  {row['sigma_px']:5.2f} px            -> " + _curve_cell(row))


def plot_path(out: Path) -> Path:
    """The hand-eye picture beside the JSON: ``localize.json`` -> ``localize_hand_eye.png``."""
    return out.with_name(f"{out.stem}_hand_eye.png")


def draw(results: dict, path: Path) -> Path:
    """Draw the hand-eye curve of a results record (its settings in the title)."""
    s = results.get("settings", {})
    cam = s.get("camera", {})
    title = (f"localization error against injected hand-eye error ({s.get('scenes', '?')} "
             f"scenes, {s.get('captures', '?')} captures, {cam.get('width', '?')} x "
             f"{cam.get('height', '?')})")
    return draw_hand_eye(results.get("hand_eye_curve", []), path, title=title,
                         target=results.get("target"))


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark from the command line; write the JSON and the hand-eye picture."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=50)
    parser.add_argument("--captures", type=int, default=config.LOCALIZATION_CAPTURES)
    parser.add_argument("--width", type=int, default=CameraSettings().width)
    parser.add_argument("--height", type=int, default=CameraSettings().height)
    parser.add_argument("--sensor-noise", type=float, default=CameraSettings().sensor_noise)
    parser.add_argument("--no-auto-exposure", action="store_true",
                        help="render at the scene's own light levels")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fen", default="startpos")
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--plot-only", action="store_true",
                        help="do not run: draw the hand-eye picture from the JSON in --out")
    args = parser.parse_args(argv)
    if args.plot_only:
        try:
            results = json.loads(args.out.read_text())
            print(f"written to {draw(results, plot_path(args.out))}")
        except (OSError, ValueError) as exc:  # no JSON, a damaged one, or nothing to draw
            parser.error(f"--plot-only: {args.out}: {exc}")
        return 0
    camera = CameraSettings(width=args.width, height=args.height,
                            sensor_noise=args.sensor_noise,
                            auto_exposure=not args.no_auto_exposure)
    results = run_benchmark(args.scenes, args.captures, camera, args.seed, args.fen)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2) + "\n")
    print_results(results)
    print(f"\nwritten to {args.out} and {draw(results, plot_path(args.out))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
