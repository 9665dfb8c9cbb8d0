"""Benchmark of the synthetic data generator: images per second end to end, at 1920 x 1080.

Makes a data set of ``--images`` images (default 5,000: the paper's size; render, labels with
masks and visibility, sensor effects, encoding, HDF5 shards) with
:func:`twin.datagen.run.generate` on ``--workers`` processes and records the wall time, the
start-up (scene build per worker, until the first image), the steady rate after it, the bytes
per sample, the resident memory of each worker every 500 images, and the share of the machine's
CPU that other processes took meanwhile (from ``/proc/stat`` less this run's own CPU time).
In the same run it measures the rasterization floor: the same views (camera, lights, materials,
size, shadow map) of the near-empty scene (table, board and wall only), colour and segmentation
rendered and read back and nothing else, on as many processes; the end-to-end rate is given as
a ratio to it (target: within 1.5x). It also times one process's stages (a profile comes with
the figures), checks on a few images that the culling leaves the pixels as they were, and reads
the data back with the crops cut on read.
Results go to ``benchmarks/results/datagen.json`` with the machine, the renderer, the commit
and the load average (other jobs on a shared machine slow every figure down: compare runs with
the load).

    python benchmarks/datagen.py [--images 5000] [--workers 2] [--width 1920 --height 1080]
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
from twin.datagen.settings import GenerationConfig

RESULTS = Path(__file__).resolve().parent / "results" / "datagen.json"
PAPER_POSITIONS = 5000
#: Issue #17's targets: 5,000 positions in 10 minutes (8.3 img/s), within 1.5x of the floor.
TARGET_MINUTES = 10.0
TARGET_FLOOR_RATIO = 1.5
#: The generator's own shard size (``twin datagen --shard-size``'s default).
GENERATOR_SHARD_SIZE = GenerationConfig.__dataclass_fields__["shard_size"].default
#: Resident memory is sampled every this many images.
RSS_EVERY = 500
#: What the floor's near-empty scene keeps of the generator's scene.
FLOOR_GEOMS = ("table", "board", "dg_wall")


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

    cfg = GenerationConfig(positions=images, width=width, height=height)
    t0 = time.perf_counter()
    maker = SampleMaker(cfg)
    build = time.perf_counter() - t0
    fens = list(self_play_positions(4 * images, seed=1).values())[::4][:images + 1]
    stages: dict[str, list[float]] = {}
    cpu_stages: dict[str, list[float]] = {}
    for i, fen in enumerate(fens):
        times, cpu = {}, {}
        t, c = time.perf_counter(), time.process_time()

        def lap(name):
            nonlocal t, c
            now, now_cpu = time.perf_counter(), time.process_time()
            times[name], cpu[name] = (now - t) * 1000, (now_cpu - c) * 1000
            t, c = now, now_cpu

        board = chess.Board(fen)
        params = draw_params(np.random.default_rng(sample_seed(0, i)), board, cfg.ranges)
        staged = maker.staged(params, board)
        K, T, _ = maker._geometry(params, params.pose())
        lap("draw + stage + camera")
        labels_of = maker.geom_labels(staged.placements, staged.beside)
        maker.renderer.update(maker.scene.data, maker.camera)
        bgr, _ = maker.renderer.bgr()
        lap("render RGB")
        labels = maker.renderer.labels(labels_of, maker.under_pieces())
        lap("render segmentation")
        maker.visibility.estimate(labels, staged.placements, maker.scene.data, K, T)
        lap("visibility")
        out, _ = maker.sensor.apply(bgr, params.sensor)
        lap("sensor effects")
        encode_image(out, "jpeg", params.sensor.jpeg_quality)
        encode_labels(labels)
        lap("encode JPEG + label PNG")
        if i:  # the first image warms the renderer up
            for k, v in times.items():
                stages.setdefault(k, []).append(v)
                cpu_stages.setdefault(k, []).append(cpu[k])
    maker.close()
    med = {k: round(statistics.median(v), 1) for k, v in stages.items()}
    med_cpu = {k: round(statistics.median(v), 1) for k, v in cpu_stages.items()}
    return {"scene_build_s": round(build, 2), "ms_per_image": med,
            "total_ms": round(sum(med.values()), 1), "cpu_ms_per_image": med_cpu,
            "total_cpu_ms": round(sum(med_cpu.values()), 1),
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


def generation_run(folder: Path, images: int, workers: int, width: int, height: int,
                   shard_size: int | None = None) -> dict:
    """Make a data set and time it."""
    from twin.datagen.run import generate
    from twin.datagen.settings import GenerationConfig

    cfg = GenerationConfig(positions=images, seed=1, width=width, height=height,
                           shard_size=shard_size or max(1, images // (4 * workers)))
    stamps: list[float] = []
    rss: list[dict] = []

    def on_image() -> None:
        stamps.append(time.perf_counter())
        if len(stamps) % RSS_EVERY == 0 or len(stamps) == 1:
            rss.append({"images": len(stamps), "workers_rss_mb": _children_rss_mb()})
            print(f"  {len(stamps)} images, {stamps[-1] - t0:.0f} s, worker RSS (MB) "
                  f"{rss[-1]['workers_rss_mb']}", flush=True)

    load_before = os.getloadavg()
    busy0, own0 = _busy_seconds(), _own_seconds()
    t0 = time.perf_counter()
    report = generate(folder, cfg, workers=workers, progress=False, on_image=on_image)
    wall = time.perf_counter() - t0
    busy1, own1 = _busy_seconds(), _own_seconds()
    others = (None if busy0 is None else
              round(max(0.0, (busy1 - busy0) - (own1 - own0)) / (wall * (os.cpu_count() or 1)), 3))
    # Steady rate: from the moment every worker has finished its first image to the end.
    first = min(len(stamps) - 1, workers)
    steady = (len(stamps) - 1 - first) / (stamps[-1] - stamps[first])
    startup = stamps[first] - t0 - first / steady
    from twin.datagen.run import llvmpipe_threads

    return {
        "workers": workers, "LP_NUM_THREADS": llvmpipe_threads(workers), "images": images,
        "shard_size": cfg.shard_size,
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
        "worker_rss_mb": rss,
        "rss_growth_mb": _rss_growth(rss),
    }


def _children_rss_mb() -> list[float]:
    """Resident memory (MB) of this process's live child processes (the workers)."""
    import multiprocessing as mp

    out = []
    for child in mp.active_children():
        try:
            for line in Path(f"/proc/{child.pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    out.append(round(int(line.split()[1]) / 1024, 1))
        except (OSError, ValueError):
            continue
    return sorted(out)


def _rss_growth(samples: list[dict]) -> float | None:
    """Largest worker RSS at the last sample less at the first full one (MB)."""
    full = [s["workers_rss_mb"] for s in samples
            if s["images"] >= RSS_EVERY and s["workers_rss_mb"]]
    return round(max(full[-1]) - max(full[0]), 1) if len(full) >= 2 else None


def _floor_worker(cfg_json: str, indices: list[int], fens: list[str], out, lp: int) -> None:
    """Render the near-empty scene's views of some images (a process of :func:`floor_run`)."""
    os.environ["LP_NUM_THREADS"] = str(lp)  # as the generator's workers have it
    import chess
    import numpy as np

    from twin.datagen.randomize import draw_params
    from twin.datagen.sample import SampleMaker
    from twin.datagen.settings import GenerationConfig, sample_seed
    from twin.scenes.culling import CULLED_GROUP

    cfg = GenerationConfig.from_dict(json.loads(cfg_json))
    maker = SampleMaker(cfg)
    model = maker.scene.model
    keep = {model.geom(n).id for n in FLOOR_GEOMS}
    empty = np.zeros(model.ngeom, np.uint8)
    out.put(("ready",))
    cpu0, t0 = time.process_time(), time.perf_counter()
    for index, fen in zip(indices, fens):
        board = chess.Board(fen)
        params = draw_params(np.random.default_rng(sample_seed(cfg.seed, index)), board,
                             cfg.ranges)
        maker.stage.apply(params, board)
        for g in range(model.ngeom):
            if g not in keep:
                model.geom_group[g] = CULLED_GROUP
        maker.renderer.update(maker.scene.data, maker.camera)
        maker.renderer.bgr()
        maker.renderer.labels(empty)
    out.put(("done", time.perf_counter() - t0, time.process_time() - cpu0))
    maker.close()


def floor_run(images: int, workers: int, width: int, height: int) -> dict:
    """The rasterization floor: the near-empty scene's views on ``workers`` processes at once."""
    import multiprocessing as mp

    from twin.datagen.positions import self_play_positions
    from twin.datagen.run import llvmpipe_threads
    from twin.datagen.settings import GenerationConfig

    cfg = GenerationConfig(positions=images, seed=1, width=width, height=height)
    fens = list(self_play_positions(images, seed=1).values())[:images]
    lp = llvmpipe_threads(workers)
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    parts = [list(range(images))[k::workers] for k in range(workers)]
    procs = [ctx.Process(target=_floor_worker, args=(json.dumps(cfg.to_dict()), part,
                                                     [fens[i] for i in part], out, lp))
             for part in parts]
    for proc in procs:
        proc.start()
    for _ in procs:  # every scene built before the clock starts
        out.get()
    t0 = time.perf_counter()
    done = [out.get() for _ in procs]
    wall = time.perf_counter() - t0
    for proc in procs:
        proc.join()
    cpu = sum(d[2] for d in done)
    return {"workers": workers, "LP_NUM_THREADS": lp, "images": images,
            "kept_geoms": list(FLOOR_GEOMS),
            "wall_s": round(wall, 2), "images_per_s": round(images / wall, 3),
            "cpu_s_per_image": round(cpu / images, 3)}


def culling_check(width: int, height: int, images: int) -> dict:
    """Pixels that differ between the generator's renders with and without the culling."""
    import chess
    import numpy as np

    from twin.datagen.frames import FrameRenderer, RenderSettings
    from twin.datagen.positions import self_play_positions
    from twin.datagen.randomize import draw_params
    from twin.datagen.sample import SampleMaker
    from twin.datagen.settings import GenerationConfig, sample_seed

    cfg = GenerationConfig(positions=images, width=width, height=height)
    maker = SampleMaker(cfg)
    full = FrameRenderer(maker.scene.model, RenderSettings(width, height, cfg.shadow_size,
                                                           cfg.samples, cull=False))
    rgb, labels, unseen = [], [], []
    for i, fen in enumerate(list(self_play_positions(images, seed=2).values())[:images]):
        board = chess.Board(fen)
        params = draw_params(np.random.default_rng(sample_seed(0, i)), board, cfg.ranges)
        staged = maker.staged(params, board)
        geom_labels = maker.geom_labels(staged.placements, staged.beside)
        out = []
        for renderer, below in ((maker.renderer, maker.under_pieces()), (full, [])):
            renderer.update(maker.scene.data, maker.camera)
            out.append((renderer.bgr()[0], renderer.labels(geom_labels, below)))
        unseen.append(maker.renderer.last_unseen)
        rgb.append(int(np.count_nonzero(np.any(out[0][0] != out[1][0], axis=-1))))
        labels.append(int(np.count_nonzero(out[0][1] != out[1][1])))
    full.close()
    maker.close()
    return {"images": images, "geoms_left_out": unseen, "rgb_differing_px": rgb,
            "label_differing_px": labels, "pixels_per_image": width * height}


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
    parser.add_argument("--images", type=int, default=PAPER_POSITIONS)
    parser.add_argument("--workers", type=int, nargs="+", default=[2])
    parser.add_argument("--width", type=int, default=1920)
    parser.add_argument("--height", type=int, default=1080)
    parser.add_argument("--profile-images", type=int, default=8)
    parser.add_argument("--shard-size", type=int, default=GENERATOR_SHARD_SIZE,
                        help="images per shard (a worker holds one shard's samples until it "
                             "writes it: its memory grows with this)")
    parser.add_argument("--floor-images", type=int, default=200)
    parser.add_argument("--check-images", type=int, default=6)
    parser.add_argument("--layouts", nargs="*", default=[],
                        help="WORKERS:LP_NUM_THREADS layouts timed first on --layout-images "
                             "each (e.g. 2:1 2:0 3:0), to choose the thread layout by measurement")
    parser.add_argument("--layout-images", type=int, default=150)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--note", default="", help="a remark stored with the results")
    args = parser.parse_args()

    from twin.datagen.run import machine_info
    from twin.machine import commit

    results = {"benchmark": "twin datagen end to end", "width": args.width,
               "height": args.height, "commit": commit(),
               "machine": {**machine_info(), **gl_info()},
               "note": ("shared machine: other engineers' jobs run at times; the 1/5/15-minute "
                        "load averages (which count this benchmark's own processes too) are "
                        "recorded before and after each run. " + args.note).strip()}
    print(json.dumps(results["machine"]))
    results["stage_profile_one_process"] = stage_profile(args.width, args.height,
                                                         args.profile_images)
    print(json.dumps(results["stage_profile_one_process"]))
    results["culling_check"] = culling_check(args.width, args.height, args.check_images)
    print(json.dumps(results["culling_check"]))
    tmp = Path(tempfile.mkdtemp(prefix="twin-datagen-bench-"))
    try:
        results["layouts"] = []
        for layout in args.layouts:
            workers, lp = (int(v) for v in layout.split(":"))
            before = os.environ.get("LP_NUM_THREADS")
            os.environ["LP_NUM_THREADS"] = str(lp)
            try:
                run = generation_run(tmp / f"layout{workers}_{lp}", args.layout_images, workers,
                                     args.width, args.height)
            finally:
                if before is None:
                    os.environ.pop("LP_NUM_THREADS")
                else:
                    os.environ["LP_NUM_THREADS"] = before
            run["LP_NUM_THREADS"] = lp
            shutil.rmtree(tmp / f"layout{workers}_{lp}", ignore_errors=True)
            print(json.dumps({k: v for k, v in run.items() if k != "worker_rss_mb"}), flush=True)
            results["layouts"].append(run)
        results["runs"] = []
        for workers in args.workers:
            floor = floor_run(args.floor_images, workers, args.width, args.height)
            print(json.dumps(floor), flush=True)
            run = generation_run(tmp / f"w{workers}", args.images, workers, args.width,
                                 args.height, args.shard_size)
            run["floor"] = floor
            run["floor_ratio"] = round(floor["images_per_s"] / run["steady_images_per_s"], 3)
            print(json.dumps({k: v for k, v in run.items() if k != "worker_rss_mb"}), flush=True)
            results["runs"].append(run)
        results["read_with_crops"] = read_run(tmp / f"w{args.workers[-1]}")
        print(json.dumps(results["read_with_crops"]))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    best = max(results["runs"], key=lambda r: r["images_per_s"])
    results["target"] = {
        "positions": PAPER_POSITIONS, "minutes": TARGET_MINUTES,
        "images_per_s": round(PAPER_POSITIONS / (60 * TARGET_MINUTES), 2),
        "floor_ratio_max": TARGET_FLOOR_RATIO,
        "met": {"rate": best["images_per_s"] >= PAPER_POSITIONS / (60 * TARGET_MINUTES)
                and best["images"] >= PAPER_POSITIONS,
                "floor_ratio": best["floor_ratio"] <= TARGET_FLOOR_RATIO,
                "memory_flat": best["rss_growth_mb"] is not None and best["rss_growth_mb"] < 50}}
    print(json.dumps(results["target"]))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(args.out)


if __name__ == "__main__":
    main()
