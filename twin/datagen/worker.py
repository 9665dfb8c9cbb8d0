"""A generator worker: one process, one rendering context, whole shards at a time.

:func:`worker_main` runs in a process started with ``spawn``. It takes shard numbers from a
task queue until it gets ``None``, makes every sample of the shard, writes the shard
atomically, and reports on a result queue: ``("progress", 1)`` per image, ``("done", shard,
info)`` per shard, ``("error", shard, exception, traceback)`` on failure, then ``("exit",)``.
It stops by itself if the process that started it has gone.
"""

from __future__ import annotations

import json
import os
import time
import traceback
from pathlib import Path

from twin.datagen.integrity import shard_record
from twin.datagen.settings import GenerationConfig


class ShardMaker:
    """Makes and writes shards of one data set (the scene is built on first use).

    Args:
        config_json: The data set's config (:meth:`GenerationConfig.to_dict` as JSON).
        positions: (fen, split) per sample index.
        folder: The data set folder.
    """

    def __init__(self, config_json: str, positions: list[tuple[str, str]], folder: str):
        self.config_json = config_json
        self.cfg = GenerationConfig.from_dict(json.loads(config_json))
        self.positions = positions
        self.folder = Path(folder)
        self._maker = None

    def _sample_maker(self):
        if self._maker is None:
            from twin.datagen.sample import SampleMaker

            self._maker = SampleMaker(self.cfg)
        return self._maker

    def make(self, shard: int, on_sample=None, keep_going=None) -> dict:
        """Make one shard and write it; return what was written: ``shard``, ``samples``,
        ``bytes``, ``sha256`` (:func:`twin.datagen.integrity.shard_record`) and ``seconds``.

        Args:
            shard: The shard number.
            on_sample: Called after each image.
            keep_going: Called before each image; the shard is abandoned when it returns False.
        """
        from twin.datagen.shards import write_shard

        start, stop = self.cfg.shard_ranges()[shard]
        maker = self._sample_maker()
        t0 = time.perf_counter()
        samples = []
        for index in range(start, stop):
            if keep_going is not None and not keep_going():
                raise SystemExit(0)
            fen, split = self.positions[index]
            samples.append(maker.make(index, fen, split))
            if on_sample is not None:
                on_sample()
        path = write_shard(self.folder, shard, start, stop, samples, self.config_json,
                           self.cfg.image_format)
        record = shard_record(path, stop - start)  # samples, bytes, sha256: for the manifest
        return {"shard": shard, **record, "seconds": time.perf_counter() - t0}

    def close(self) -> None:
        """Free the renderer, if one was made."""
        if self._maker is not None:
            self._maker.close()
            self._maker = None


def _parent_alive(ppid: int) -> bool:
    return os.getppid() == ppid


def worker_main(config_json: str, positions: list[tuple[str, str]], folder: str, tasks, results,
                lp_threads: int) -> None:
    """Entry point of a worker process (see the module docstring)."""
    os.environ["LP_NUM_THREADS"] = str(lp_threads)  # before the GL context exists
    import cv2

    cv2.setNumThreads(1)
    ppid = os.getppid()
    maker = ShardMaker(config_json, positions, folder)
    try:
        while _parent_alive(ppid):
            shard = tasks.get()
            if shard is None:
                break
            try:
                info = maker.make(shard, on_sample=lambda: results.put(("progress", 1)),
                                  keep_going=lambda: _parent_alive(ppid))
            except Exception as exc:  # reported to the parent, which stops the run
                results.put(("error", shard, _picklable(exc), traceback.format_exc()))
                break
            results.put(("done", shard, info))
    finally:
        maker.close()
        results.put(("exit",))


def _picklable(exc: Exception) -> Exception:
    import pickle

    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:
        return RuntimeError(f"{type(exc).__name__}: {exc}")
