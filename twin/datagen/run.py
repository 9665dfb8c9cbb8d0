"""Making a data set: checks, manifest, worker processes, progress, resume.

:func:`generate` is what ``twin datagen`` runs. Work is split by index range into shards
(:meth:`GenerationConfig.shard_ranges`), never by worker, and every image depends only on the
config and its index, so the data set is the same whatever the number of workers. A killed run
leaves complete shards and at most one hidden temporary file per worker; ``resume=True``
removes those and makes the missing shards, so the data set ends up with no gap and no
duplicate.

Each shard's record (samples, bytes, SHA-256: :mod:`twin.datagen.integrity`) goes into the
manifest as soon as the shard is written. A resumed run first re-checks every finished shard
against its record and remakes a damaged one: every image depends only on the config and its
index, so the remade shard has the bytes the original had.

The shards run on local worker processes, in this process, or as Ray tasks (``ray``:
:mod:`twin.datagen.ray_backend`); a job array's part (``part``: :mod:`twin.datagen.parts`) makes
and checks only its own shards and keeps its own manifest, touching nothing of the other parts.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import platform
import queue
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from twin.datagen.errors import DatagenError, DatasetDirError, DiskFullError
from twin.datagen.integrity import check_shard, shard_record
from twin.datagen.manifest import MANIFEST, Manifest, read_manifest
from twin.datagen.settings import GenerationConfig
from twin.datagen.shards import is_temp, shard_name
from twin.errors import TwinError
from twin.files import is_disk_full


@dataclass
class RunReport:
    """What a run did.

    Attributes:
        folder: The data set folder.
        made: Images made by this run.
        shards: Shards written by this run.
        total: Images in the data set (in the part, for a part).
        seconds: Wall time of the rendering part of the run.
        bytes: Bytes of the shards written by this run.
        remade: The damaged shards this run found (and made again), as file names.
    """

    folder: Path
    made: int
    shards: int
    total: int
    seconds: float
    bytes: int
    remade: list[str] = field(default_factory=list)

    @property
    def images_per_second(self) -> float:
        """Images made per second of wall time."""
        return self.made / self.seconds if self.seconds > 0 else 0.0


def _disk_full(folder: Path) -> DiskFullError:
    return DiskFullError(f"the disk holding {folder} is full; the shards completed so far are "
                         f"kept; free some space and run again with --resume")


def prepare(folder: str | os.PathLike, cfg: GenerationConfig | None, resume: bool) -> Manifest:
    """Check the output folder and return the data set's manifest (written if new).

    Args:
        folder: The data set folder.
        cfg: The settings of a new data set (None: take them from the folder's manifest; only
            with ``resume``).
        resume: Complete the data set already in the folder.

    Raises:
        DatasetDirError: If the folder holds something else, or a data set while ``resume`` is
            not set, or one made with other settings, or no data set while ``resume`` is set.
        twin.core.pgn.PgnError, twin.datagen.errors.NotEnoughPositionsError: For bad positions
            input.
        DiskFullError: If the manifest cannot be written for lack of space.
    """
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise DatasetDirError(f"{folder} exists and is not a folder")
    entries = [p.name for p in folder.iterdir()] if folder.is_dir() else []
    if MANIFEST in entries:
        manifest = read_manifest(folder)
        done = sum((folder / s["file"]).exists() for s in manifest.shards())
        if not resume:
            state = "a complete data set" if manifest.complete else \
                f"an unfinished data set ({done} of {len(manifest.shards())} shards)"
            raise DatasetDirError(f"{folder} already holds {state}; pass --resume to complete it "
                                  f"or choose another folder")
        if cfg is not None and cfg.to_dict() != manifest.config.to_dict():
            mine, theirs = cfg.to_dict(), manifest.config.to_dict()
            diff = ", ".join(f"{k}: {theirs[k]!r} there, {mine[k]!r} asked" for k in mine
                             if mine[k] != theirs.get(k))
            raise DatasetDirError(f"{folder} holds a data set made with other settings ({diff})")
        return manifest
    if resume or cfg is None:
        what = "does not exist" if not folder.exists() else f"holds no {MANIFEST}"
        raise DatasetDirError(f"nothing to resume: {folder} {what}; leave out --resume to make "
                              f"a new data set")
    if any(not (is_temp(name) or name.startswith(f".{MANIFEST}.tmp-")) for name in entries):
        raise DatasetDirError(f"{folder} is not empty and holds no data set ({len(entries)} "
                              f"entries); choose an empty or new folder")
    from twin.datagen.positions import dataset_positions

    positions = dataset_positions(cfg.positions, cfg.seed, cfg.pgn)
    manifest = Manifest(cfg, positions)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        manifest.write(folder)
    except OSError as exc:
        if is_disk_full(exc):
            raise _disk_full(folder) from None
        raise DatasetDirError(f"cannot write {folder / MANIFEST}: {exc.strerror or exc}") from None
    return manifest


def pending_shards(folder: Path, manifest: Manifest) -> list[int]:
    """Remove leftover temporary files and return the shards still to be made (of a part: only
    its own, so that the other parts' files in a shared folder are left alone)."""
    owned = manifest.owned()
    mine = None if manifest.part is None else {f".{shard_name(k)}" for k in owned}
    for path in folder.iterdir():
        ours = is_temp(path.name) and (mine is None or path.name.partition(".tmp-")[0] in mine)
        if ours or path.name.startswith(f".{manifest.file_name}.tmp-"):
            path.unlink(missing_ok=True)
    return [k for k in owned if not (folder / shard_name(k)).exists()]


def recheck_shards(folder: Path, manifest: Manifest) -> list[str]:
    """Check every finished shard against its manifest record; remove and return the damaged.

    A shard with a record is compared by SHA-256 (every byte read). One without (a manifest
    from before records were kept, or a run killed between the shard's rename and the
    manifest's update) is opened and its range and row count checked; if sound, its record is
    added to the manifest now.
    """
    damaged = []
    entries = manifest.shards()
    for entry in (entries[k] for k in manifest.owned()):
        path = folder / entry["file"]
        if not path.exists():
            continue
        if check_shard(path, entry, full=True) is not None:
            path.unlink()
            manifest.records.pop(entry["file"], None)
            damaged.append(entry["file"])
        elif "sha256" not in entry:
            manifest.records[entry["file"]] = shard_record(path, entry["stop"] - entry["start"])
    return damaged


def _write_manifest(folder: Path, manifest: Manifest) -> None:
    try:
        manifest.write(folder)
    except OSError as exc:
        if is_disk_full(exc):
            raise _disk_full(folder) from None
        raise


def _progress_bar(total: int, initial: int, enabled: bool, on_image: Callable[[], None] | None):
    from tqdm import tqdm

    class _Bar(tqdm):
        def update(self, n=1):
            if on_image is not None:
                for _ in range(n):
                    on_image()
            return super().update(n)

    return _Bar(total=total, initial=initial, unit="img", disable=not enabled, smoothing=0.05,
                dynamic_ncols=True, desc="datagen")


def _run_in_process(folder: Path, manifest: Manifest, todo: list[int], bar,
                    on_done: Callable[[dict], None]) -> list[dict]:
    from twin.datagen.worker import ShardMaker

    maker = ShardMaker(json.dumps(manifest.config.to_dict()),
                       [(p.fen, p.split) for p in manifest.positions], str(folder))
    done = []
    try:
        for shard in todo:
            done.append(maker.make(shard, on_sample=lambda: bar.update(1)))
            on_done(done[-1])
        return done
    finally:
        maker.close()


def _run_workers(folder: Path, manifest: Manifest, todo: list[int], workers: int, bar,
                 lp_threads: int, on_done: Callable[[dict], None]) -> list[dict]:
    from twin.datagen.worker import worker_main

    ctx = mp.get_context("spawn")
    tasks, results = ctx.Queue(), ctx.Queue()
    for shard in todo:
        tasks.put(shard)
    for _ in range(workers):
        tasks.put(None)
    args = (json.dumps(manifest.config.to_dict()), [(p.fen, p.split) for p in manifest.positions],
            str(folder), tasks, results, lp_threads)
    procs = [ctx.Process(target=worker_main, args=args, daemon=True, name=f"datagen-{i}")
             for i in range(workers)]
    for p in procs:
        p.start()
    done: list[dict] = []
    exited = 0
    try:
        while len(done) < len(todo):
            try:
                message = results.get(timeout=0.5)
            except queue.Empty:
                dead = [p for p in procs if p.exitcode not in (None, 0)]
                if dead or (exited == workers and len(done) < len(todo)):
                    code = dead[0].exitcode if dead else 0
                    how = f"was killed by signal {-code}" if code < 0 else f"exited ({code})"
                    raise DatagenError(
                        f"a worker process {how}; {len(done)} shards of this run are complete "
                        f"and kept; run again with --resume to finish") from None
                continue
            if message[0] == "progress":
                bar.update(message[1])
            elif message[0] == "done":
                done.append(message[2])
                on_done(message[2])
            elif message[0] == "error":
                _, shard, exc, trace = message
                if isinstance(exc, TwinError):
                    raise exc
                raise RuntimeError(f"a worker failed on shard {shard}:\n{trace}")
            elif message[0] == "exit":
                exited += 1
    finally:
        for p in procs:
            if p.is_alive() and len(done) < len(todo):
                p.terminate()
        for p in procs:
            p.join(timeout=10)
    return done


def llvmpipe_threads(workers: int) -> int:
    """Rasterizer threads of Mesa's llvmpipe per worker: ``LP_NUM_THREADS`` when the user set
    it (0: rasterize in the worker's own thread), else the cores shared out among the workers."""
    value = os.environ.get("LP_NUM_THREADS", "")
    if value.strip().isdigit():
        return int(value)
    return max(1, (os.cpu_count() or 1) // workers)


def machine_info() -> dict:
    """Return the machine and renderer facts recorded with a run."""
    info = {"platform": platform.platform(), "python": platform.python_version(),
            "cpus": os.cpu_count(), "MUJOCO_GL": os.environ.get("MUJOCO_GL")}
    try:
        info["load_average"] = list(os.getloadavg())
    except OSError:
        pass
    return info


def plan_text(folder: Path, cfg: GenerationConfig, workers: int, ray: str | None = None,
              part: tuple[int, int] | None = None) -> str:
    """Return the one-line plan of a data set: positions, size, workers, shards, folder."""
    shards = len(cfg.shard_ranges())
    workers = min(workers, shards)
    where = "in this process" if workers == 0 else \
        f"on {workers} worker process{'es' if workers != 1 else ''}"
    if ray is not None:
        where = f"as Ray tasks on the Ray cluster at {ray}" if ray else \
            f"as Ray tasks on a local Ray with {workers} CPUs"
    mine = "" if part is None else \
        f" (part {part[0]}/{part[1]}: {len(range(part[0], shards, part[1]))} of them)"
    return (f"datagen: {cfg.positions} positions at {cfg.width} x {cfg.height} "
            f"({cfg.image_format}) in {shards} shards of up to {cfg.shard_size}{mine}, {where}, "
            f"into {folder}")


def generate(folder: str | os.PathLike, cfg: GenerationConfig | None, *, workers: int = 1,
             resume: bool = False, progress: bool = True,
             on_image: Callable[[], None] | None = None,
             notify: Callable[[str], None] | None = None, ray: str | None = None,
             part: tuple[int, int] | None = None) -> RunReport:
    """Make (or complete, with ``resume``) a data set in a folder.

    Args:
        folder: The data set folder (created if needed; must be empty for a new data set).
        cfg: Its settings (None with ``resume``: those of the folder's manifest).
        workers: Worker processes (0: render in this process, for debugging).
        resume: Complete the data set the folder holds.
        progress: Show a progress bar (tqdm, on stderr) with rate and ETA.
        on_image: Called in this process each time an image is done (e.g. for timing).
        notify: Called with each line to show the user before the work (the damaged shards
            found, the plan); the command line prints them on stderr.
        ray: Run the shards as Ray tasks: on the cluster at this address, or ``""`` on a local
            Ray with ``workers`` CPUs (None: worker processes of this machine).
        part: ``(I, N)``: make only part I of N, with its own manifest
            (:func:`twin.datagen.parts.prepare_part`; ``twin datagen merge`` joins the parts).

    Raises:
        DatasetDirError, PgnError, NotEnoughPositionsError, DiskFullError, DatagenError:
            See :func:`prepare`; a worker's death or error stops the run, keeping every
            complete shard.
    """
    folder = Path(folder)
    say = notify or (lambda line: None)
    if ray is not None:
        from twin.datagen.ray_backend import import_ray

        if workers < 1:
            raise DatagenError("datagen --ray runs the shards as Ray tasks: --workers (the CPUs "
                               "of a local Ray) must be at least 1")
        import_ray()  # a missing Ray is told before the folder is touched
    if part is None:
        manifest = prepare(folder, cfg, resume)
    else:
        from twin.datagen.parts import prepare_part

        manifest = prepare_part(folder, cfg, part, resume)
    # after every check (an error is one line, no plan before it), before any rendering
    say(plan_text(folder, manifest.config, workers, ray, part))
    pending_shards(folder, manifest)  # leftover temporary files go first
    remade = recheck_shards(folder, manifest)
    if remade:  # the manifest must not say complete while a shard is gone
        manifest.complete = False
        _write_manifest(folder, manifest)
    for name in remade:
        say(f"datagen: {folder / name} is damaged (it differs from its manifest record): "
            f"making it again")
    todo = pending_shards(folder, manifest)
    ranges = manifest.config.shard_ranges()
    remaining = sum(ranges[k][1] - ranges[k][0] for k in todo)
    owned = sum(ranges[k][1] - ranges[k][0] for k in manifest.owned())
    workers = max(0, min(workers, len(todo)))
    if resume:
        say(f"datagen: resuming: {remaining} images in {len(todo)} of "
            f"{len(manifest.owned())} shards still to make")

    def on_done(info: dict) -> None:
        manifest.records[shard_name(info["shard"])] = {k: info[k] for k in
                                                       ("samples", "bytes", "sha256")}
        _write_manifest(folder, manifest)

    t0 = time.perf_counter()
    with _progress_bar(owned, owned - remaining, progress, on_image) as bar:
        if not todo:
            done = []
        elif ray is not None:
            from twin.datagen.ray_backend import run_on_ray

            done = run_on_ray(folder, manifest, todo, ray, workers, bar, on_done)
        elif workers == 0:
            done = _run_in_process(folder, manifest, todo, bar, on_done)
        else:
            lp_threads = llvmpipe_threads(workers)
            done = _run_workers(folder, manifest, todo, workers, bar, lp_threads, on_done)
    seconds = time.perf_counter() - t0
    report = RunReport(folder, sum(d["samples"] for d in done), len(done), owned, seconds,
                       sum(d["bytes"] for d in done), remade)
    manifest.complete = not pending_shards(folder, manifest)
    where = {} if ray is None else {"ray": ray or "local"}
    if part is not None:
        where["part"] = f"{part[0]}/{part[1]}"
    manifest.runs.append({"made": report.made, "shards": report.shards, "workers": workers,
                          **where, "seconds": round(seconds, 3),
                          "time": time.strftime("%Y-%m-%dT%H:%M:%S"),
                          **machine_info()})
    _write_manifest(folder, manifest)
    return report
