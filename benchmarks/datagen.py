"""Benchmark of the synthetic data generator: images per second end to end, at 1920 x 1080.

For each worker count, makes a data set of ``--images`` images (render, labels, sensor effects,
encoding, HDF5 shards) with :func:`twin.datagen.run.generate` and records the wall time, the
start-up (scene build per worker, until the first image), the steady rate after it, the
time 5,000 positions would take, the bytes per sample, and the share of the machine's CPU that
other processes took meanwhile (from ``/proc/stat`` less this run's own CPU time). It also times one process's stages
(so a profile comes with the figures), and reading the data back with the crops cut on read.
Results go to ``benchmarks/results/datagen.json`` with the machine, the renderer and the load
average (other jobs on a shared machine slow every figure down: compare runs with the load).

    python benchmarks/datagen.py [--images 60] [--workers 1 2] [--width 1920 --height 1080]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import twin  # noqa: F401  (sets MUJOCO_GL before MuJoCo loads)

RESULTS = Path(__file__).resolve().parent / "results" / "datagen.json"
PAPER_POSITIONS = 5000


def gl_info() -> dict:
    """Return the OpenGL renderer, version and vendor strings of an off-screen context."""
    try:
        import mujoco
        from OpenGL import GL

        ctx = mujoco.GLContext(16, 16)
        ctx.make_current()
        info = {k: GL.glGetString(v).decode() for k, v in
                (("GL_RENDERER", GL.GL_RENDERER), ("GL_VERSION", GL.GL_VERSION),
                 ("GL_VENDOR", GL.GL_VENDOR))}
        ctx.free()
        return info
    except Exception as exc:  # the figures stand without it
        return {"GL_RENDERER": f"unknown ({type(exc).__name__})"}


def stage_profile(width: int, height: int, images: int) -> dict:
    """Time the stages of making a sample in this process (ms per image, median)."""
    import chess
    import numpy as np

    from twin.datagen.positions import self_play_positions
    from twin.datagen.randomize import draw_params
    from twin.datagen.sample import SampleMaker
    from twin.datagen.codec import encode_image, encode_labels
    from twin.datagen.settings import GenerationConfig, sample_seed
    from twin.scenes.builder import piece_body_name

    cfg = GenerationConfig(positions=images, width=width, height=height)
    t0 = time.perf_counter()
    maker = SampleMaker(cfg)
    build = time.perf_counter() - t0
    fens = list(self_play_positions(4 * images, seed=1).values())[::4][:images + 1]
    stages: dict[str, list[float]] = {}
    for i, fen in enumerate(fens):
        times = {}
        t = time.perf_counter()

        def lap(name):
            nonlocal t
            now = time.perf_counter()
            times[name] = (now - t) * 1000
            t = now

        board = chess.Board(fen)
        params = draw_params(np.random.default_rng(sample_seed(0, i)), board, cfg.ranges)
        staged = maker.stage.apply(params, board)
        T, _ = maker._geometry(params.pose())
        lap("draw + stage + camera")
        labels_of = maker._base_labels.copy()
        for p in staged.placements:
            labels_of[maker._piece_geoms[piece_body_name(p.name)]] = p.square + 1
        maker.renderer.update(maker.scene.data, maker.camera)
        bgr, _ = maker.renderer.bgr()
        lap("render RGB")
        labels = maker.renderer.labels(labels_of, maker._under_pieces())
        lap("render segmentation")
        maker.visibility.estimate(labels, staged.placements, maker.scene.data, maker.K, T)
        lap("visibility")
        out, _ = maker.sensor.apply(bgr, params.sensor)
        lap("sensor effects")
        encode_image(out, "jpeg", params.sensor.jpeg_quality)
        encode_labels(labels)
        lap("encode JPEG + label PNG")
        if i:  # the first image warms the renderer up
            for k, v in times.items():
                stages.setdefault(k, []).append(v)
    maker.close()
    med = {k: round(statistics.median(v), 1) for k, v in stages.items()}
    return {"scene_build_s": round(build, 2), "ms_per_image": med,
            "total_ms": round(sum(med.values()), 1),
            "LP_NUM_THREADS": os.environ.get("LP_NUM_THREADS", "(all cores)")}


def _busy_seconds() -> float | None:
    """CPU seconds all processes of the machine have used so far (Linux), or None."""
    try:
        fields = [int(v) for v in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
    except (OSError, ValueError):
        return None
    idle = fields[3] + fields[4]  # idle + iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _own_seconds() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def generation_run(folder: Path, images: int, workers: int, width: int, height: int) -> dict:
    """Make a data set and time it."""
    from twin.datagen.run import generate
    from twin.datagen.settings import GenerationConfig

    cfg = GenerationConfig(positions=images, seed=1, width=width, height=height,
                           shard_size=max(1, images // (4 * workers)))
    stamps: list[float] = []
    load_before = os.getloadavg()
    busy0, own0 = _busy_seconds(), _own_seconds()
    t0 = time.perf_counter()
    report = generate(folder, cfg, workers=workers, progress=False,
                      on_image=lambda: stamps.append(time.perf_counter()))
    wall = time.perf_counter() - t0
    busy1, own1 = _busy_seconds(), _own_seconds()
    others = (None if busy0 is None else
              round(max(0.0, (busy1 - busy0) - (own1 - own0)) / (wall * (os.cpu_count() or 1)), 3))
    # Steady rate: from the moment every worker has finished its first image to the end.
    first = min(len(stamps) - 1, workers)
    steady = (len(stamps) - 1 - first) / (stamps[-1] - stamps[first])
    startup = stamps[first] - t0 - first / steady
    return {
        "workers": workers, "images": images, "shard_size": cfg.shard_size,
        "wall_s": round(wall, 2), "images_per_s": round(images / wall, 3),
        "startup_s": round(startup, 2), "steady_images_per_s": round(steady, 3),
        "extrapolated_5000_positions_min": round((startup + PAPER_POSITIONS / steady) / 60, 1),
        "bytes_per_sample": round(report.bytes / images),
        "cpu_used_by_this_run_s": round(own1 - own0, 1),
        "cpu_s_per_image": round((own1 - own0) / images, 3),
        "cpu_share_taken_by_other_processes": others,
        # what the CPU time per image allows on this machine with no other job (an upper bound)
        "images_per_s_if_machine_idle": round((os.cpu_count() or 1) * images / (own1 - own0), 2),
        "load_average_before": [round(v, 2) for v in load_before],
        "load_average_after": [round(v, 2) for v in os.getloadavg()],
    }


def read_run(folder: Path) -> dict:
    """Read a data set back: decode, project the board, cut every crop."""
    from twin.datagen.reader import SyntheticDataset

    t0 = time.perf_counter()
    n = crops = 0
    with SyntheticDataset(folder) as ds:
        for sample in ds:
            crops += len(sample.occupancy_crops()) + len(sample.piece_crops())
            n += 1
    wall = time.perf_counter() - t0
    return {"images": n, "crops": crops, "images_per_s": round(n / wall, 2),
            "note": "crops are cut on read: 64 occupancy + one piece crop per occupied square"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--images", type=int, default=60)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--width", type=int, default=1920)
    parser.add_argument("--height", type=int, default=1080)
    parser.add_argument("--profile-images", type=int, default=8)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--note", default="", help="a remark stored with the results")
    args = parser.parse_args()

    from twin.datagen.run import machine_info

    results = {"benchmark": "twin datagen end to end", "width": args.width,
               "height": args.height, "machine": {**machine_info(), **gl_info()},
               "note": ("shared machine: other engineers' jobs run at times; the 1/5/15-minute "
                        "load averages (which count this benchmark's own processes too) are "
                        "recorded before and after each run. " + args.note).strip()}
    print(json.dumps(results["machine"]))
    results["stage_profile_one_process"] = stage_profile(args.width, args.height,
                                                         args.profile_images)
    print(json.dumps(results["stage_profile_one_process"]))
    tmp = Path(tempfile.mkdtemp(prefix="twin-datagen-bench-"))
    try:
        results["runs"] = []
        for workers in args.workers:
            run = generation_run(tmp / f"w{workers}", args.images, workers, args.width, args.height)
            print(json.dumps(run))
            results["runs"].append(run)
        results["read_with_crops"] = read_run(tmp / f"w{args.workers[-1]}")
        print(json.dumps(results["read_with_crops"]))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    results["target"] = {"positions": PAPER_POSITIONS, "minutes": 20,
                         "images_per_s": round(PAPER_POSITIONS / 1200, 2)}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(args.out)


if __name__ == "__main__":
    main()
