"""Shards as Ray tasks (``twin datagen --ray [ADDRESS]``): the data generator on a Ray cluster.

Ray is the optional extra ``scale`` (``pip install 'chess-twin[scale]'``) and is imported only
here, inside :func:`run_on_ray`. Each shard is one Ray task (one CPU) that runs the very code a
local worker process runs (:class:`twin.datagen.worker.ShardMaker`): it renders the shard's
images and writes the shard into the data set folder with the same atomic write (temporary name,
fsync, rename). This process keeps the manifest: it records each shard as its task returns, so
the folder obeys the local run's rules: a shard file that exists is whole, a killed run is
completed by ``--resume`` (run locally or on Ray), and the same seed gives the same bytes.

On a cluster the folder must therefore be one path that this process and every Ray node see
(a shared file system), and every node must run the same chess-twin and libraries (MuJoCo, Mesa,
OpenCV): those decide the pixels. A Ray worker process builds its scene once and keeps it for
the next shard of the same data set, as a local worker does.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from twin.datagen.errors import DatagenError
from twin.datagen.manifest import Manifest
from twin.errors import TwinError

#: The shard maker of this Ray worker process: ``(config_json, ShardMaker)``.
_cached = None


def make_shard(config_json: str, positions: list[tuple[str, str]], folder: str,
               shard: int) -> dict:
    """Make one shard in a Ray worker process; return its record (as ShardMaker.make does)."""
    global _cached
    from twin.datagen.worker import ShardMaker

    if _cached is None or _cached[0] != config_json:
        if _cached is not None:
            _cached[1].close()
        # one task per CPU, as a local worker per CPU: one rasterizer thread each, unless the
        # user set LP_NUM_THREADS on the node; before the GL context exists
        os.environ.setdefault("LP_NUM_THREADS", "1")
        import cv2

        cv2.setNumThreads(1)
        _cached = (config_json, ShardMaker(config_json, positions, folder))
    maker = _cached[1]
    maker.folder = Path(folder)  # the same settings make the same images, in any folder
    return maker.make(shard)


def import_ray():
    """Return the ``ray`` module (checked before a data set folder is touched).

    Raises:
        DatagenError: If Ray is not installed, saying how to install it.
    """
    try:
        import ray
    except ImportError:
        raise DatagenError("datagen --ray needs Ray, which is not installed: pip install "
                           "'chess-twin[scale]'") from None
    return ray


#: Seconds to wait for a cluster's HOST:PORT to answer before ray.init (which waits minutes).
REACH_TIMEOUT_S = 10.0


def check_reachable(address: str, timeout: float = REACH_TIMEOUT_S) -> None:
    """Refuse at once a ``HOST:PORT`` or ``ray://HOST:PORT`` nothing answers on.

    ``ray.init`` on an address where nothing listens retries for minutes before it gives up;
    one TCP connection with a short timeout tells the user the same thing in seconds. ``auto``
    (the address of the node's running Ray) is left to Ray.

    Raises:
        DatagenError: Nothing accepts a connection at the address within ``timeout``.
    """
    import socket

    hostport = address.removeprefix("ray://")
    host, sep, port = hostport.rpartition(":")
    if not sep or not port.isdigit():
        return
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout):
            pass
    except OSError as exc:
        raise DatagenError(f"datagen --ray: nothing answers at {address} ({exc.strerror or exc}"
                           f"); is the Ray head running (ray start --head) and the port "
                           f"open?") from None


def _connect(ray, address: str, cpus: int) -> bool:
    """Start or join Ray unless this process already has; return whether it was started here."""
    if ray.is_initialized():
        return False
    where = f"the Ray cluster at {address}" if address else "a local Ray"
    if address:
        check_reachable(address)
    try:
        if address:
            ray.init(address=address)
        else:  # "local": a new instance even when RAY_ADDRESS names a cluster
            ray.init(address="local", num_cpus=cpus, include_dashboard=False)
    except (ConnectionError, ValueError, RuntimeError, TimeoutError) as exc:
        text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise DatagenError(f"datagen --ray: cannot start or join {where}: {text}") from None
    return True


def _failure(ray, exc: Exception, shard: int, done: int) -> Exception:
    """Return the error to raise for a failed task: the user's error it raised, or a line."""
    cause = getattr(exc, "cause", None)
    if isinstance(exc, ray.exceptions.RayTaskError) and isinstance(cause, TwinError):
        return cause
    if isinstance(exc, ray.exceptions.RayTaskError):
        return RuntimeError(f"a Ray task failed on shard {shard}:\n{exc}")
    return DatagenError(f"a Ray task on shard {shard} was lost ({type(exc).__name__}); {done} "
                        f"shards of this run are complete and kept; run again with --resume to "
                        f"finish")


def run_on_ray(folder: Path, manifest: Manifest, todo: list[int], address: str, cpus: int, bar,
               on_done) -> list[dict]:
    """Make the shards ``todo`` as Ray tasks; call ``on_done(record)`` as each is written.

    Args:
        folder: The data set folder (shared by every Ray node).
        manifest: The data set's manifest (its config and positions go to the tasks).
        todo: The shard numbers to make.
        address: The Ray cluster's address (``ray.init(address=...)``), or ``""`` for a local
            Ray with ``cpus`` CPUs. A Ray this process already started or joined is used as is
            (and left running).
        cpus: CPUs of a local Ray.
        bar: The progress bar (advanced by a shard's images when its task returns).
        on_done: Called in this process with each shard's record.

    Raises:
        DatagenError: If Ray is missing or cannot be reached, or a task was lost (the shards
            written so far are kept); the :class:`TwinError` a task raised (a full disk, say).
    """
    ray = import_ray()
    started = _connect(ray, address, cpus)
    try:
        task = ray.remote(num_cpus=1)(make_shard)
        config_json = json.dumps(manifest.config.to_dict())
        positions = ray.put([(p.fen, p.split) for p in manifest.positions])  # sent once
        shard_of = {task.remote(config_json, positions, str(folder), k): k for k in todo}
        pending = list(shard_of)
        done: list[dict] = []
        try:
            while pending:
                ready, pending = ray.wait(pending, num_returns=1)
                try:
                    info = ray.get(ready[0])
                except ray.exceptions.RayError as exc:
                    raise _failure(ray, exc, shard_of[ready[0]], len(done)) from None
                bar.update(info["samples"])
                done.append(info)
                on_done(info)
        finally:
            for ref in pending:  # after an error or Ctrl-C: stop the shards not yet written
                ray.cancel(ref, force=True)
        return done
    finally:
        if started:
            ray.shutdown()
