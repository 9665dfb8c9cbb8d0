"""Training on several processes under ``torchrun``: DistributedDataParallel, one process a rank.

``torchrun --nproc_per_node N -m twin.cli train ...`` starts N copies of ``twin train`` and
gives each its ``WORLD_SIZE``, ``RANK`` and ``LOCAL_RANK``; :func:`from_environment` reads them.
Without them (a plain ``twin train``, or ``torchrun`` with one process) the run is the single
process it always was: :data:`SINGLE` changes nothing, and no process group is made.

What a rank does differently, and why:

- The process group uses gloo on the CPU and NCCL on GPUs (each rank on ``cuda:LOCAL_RANK``).
- The data: every rank walks the same seeded epoch order in the same chunks (the chunk stays the
  unit of resume) and reads its own part of each chunk, every ``WORLD_SIZE``-th image from its
  rank on (:func:`rank_share`): the ranks' parts are disjoint and cover the epoch, as
  ``torch.utils.data.DistributedSampler``'s are. Only a chunk with fewer images than ranks
  repeats one, so that no rank is left without data.
- Every step is a collective: DDP averages the gradients of all ranks in ``backward``. So every
  rank takes the same number of steps in a chunk: the rank with the most crops sets it, and the
  others repeat their own crops from the start to fill it (:meth:`Context.pad_order`), as
  DistributedSampler pads. The repeats train but are not counted in the metrics. This keeps the
  ranks' optimizers in lockstep, which ``DDP.join`` would not (a rank that joins early skips
  its optimizer steps, and Adam's moments drift apart).
- ``--batch-size`` is the batch of each rank: a step averages ``WORLD_SIZE x batch-size`` crops.
  The learning rate is used as given, not scaled.
- The training sums and the validation figures are summed over the ranks
  (:meth:`Context.agree_sums`, :meth:`Context.combine`), so every rank holds the same history,
  and the state that rank 0 saves is the whole run's. Validation is split across the ranks too.
- Only rank 0 writes (state, checkpoints, metrics, summary, pictures) and shows progress. A
  resumed run's ranks each load the same ``state.pt``; DDP broadcasts rank 0's weights when it
  wraps the model anyway. Checkpoints hold the unwrapped module's state dict, so they are the
  same format as a single process's and load into either.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass

import numpy as np
import torch
import torch.distributed as dist
from torch import nn

from twin.perception.errors import TrainingDataError

__all__ = ["Context", "SINGLE", "from_environment", "rank_share", "backend_for"]


def rank_share(chunk: np.ndarray, rank: int, world_size: int) -> np.ndarray:
    """A rank's images of a chunk: every ``world_size``-th one from its rank on.

    The shares of all ranks are disjoint and together are the chunk. A chunk with fewer images
    than ranks (an epoch's short last chunk) gives a rank without one of its own a repeat of
    image ``rank % len(chunk)``, so that every rank has data to train on.
    """
    chunk = np.asarray(chunk)
    if world_size <= 1:
        return chunk
    if 0 < len(chunk) < world_size:
        return chunk[[rank % len(chunk)]]
    return chunk[rank::world_size]


def backend_for(device: torch.device) -> str:
    """The process group's backend: NCCL for GPUs, gloo for the CPU."""
    return "nccl" if device.type == "cuda" else "gloo"


@dataclass(frozen=True)
class Context:
    """Which rank of how many this process is.

    Attributes:
        world_size: Number of processes (1: not distributed).
        rank: This process's rank (0 writes).
        local_rank: Its rank on this machine (its GPU).
    """

    world_size: int = 1
    rank: int = 0
    local_rank: int = 0

    @property
    def enabled(self) -> bool:
        """Whether there is more than one process."""
        return self.world_size > 1

    @property
    def is_main(self) -> bool:
        """Whether this process writes the run's files (rank 0)."""
        return self.rank == 0

    @property
    def seed_parts(self) -> tuple[int, ...]:
        """What a rank adds to the seed of its draws (nothing for a single process)."""
        return (self.world_size, self.rank) if self.enabled else ()

    def device(self, device: torch.device) -> torch.device:
        """The rank's device: ``cuda:LOCAL_RANK`` for a GPU run, else ``device`` unchanged."""
        if self.enabled and device.type == "cuda":
            return torch.device("cuda", self.local_rank)
        return device

    @contextlib.contextmanager
    def session(self, device: torch.device):
        """Join the process group for the block and leave it after (nothing if not enabled).

        On a normal end the ranks meet at a barrier first, so that no rank leaves while rank 0
        still writes; after an error they do not (the others may never come), and torchrun stops
        the rest.
        """
        if not self.enabled:
            yield self
            return
        if device.type == "cuda":
            torch.cuda.set_device(device)
        dist.init_process_group(backend_for(device), rank=self.rank, world_size=self.world_size,
                                **({"device_id": device} if device.type == "cuda" else {}))
        try:
            yield self
            self.barrier()
        finally:
            dist.destroy_process_group()

    def barrier(self) -> None:
        """Wait for every rank (nothing if not enabled)."""
        if self.enabled:
            dist.barrier()

    def wrap(self, model: nn.Module, device: torch.device) -> nn.Module:
        """The model as DDP wraps it (the module itself if not enabled).

        Wrap again whenever the trainable parameters change (a phase starts): DDP's reducer
        tracks the parameters that required a gradient when it was made.
        """
        if not self.enabled:
            return model
        ids = [device.index] if device.type == "cuda" else None
        return nn.parallel.DistributedDataParallel(model, device_ids=ids)

    def same_buffers(self, model: nn.Module) -> None:
        """Give every rank rank 0's buffers (batch norm's running statistics).

        DDP broadcasts them before each forward pass, but the last training step then updates
        each rank's own copy; validation must see the model rank 0 saves.
        """
        if self.enabled:
            for buffer in model.buffers():
                dist.broadcast(buffer, 0)

    def _all_reduce(self, values, op) -> np.ndarray:
        t = torch.tensor(np.asarray(values, np.float64), dtype=torch.float64)
        if dist.get_backend() == "nccl":  # NCCL reduces GPU tensors only (the rank's own GPU)
            t = t.cuda()
        dist.all_reduce(t, op=op)
        return t.cpu().numpy()

    def pad_order(self, order: np.ndarray) -> tuple[np.ndarray, int]:
        """A chunk's visiting order of crops, filled to the longest rank's by repeating its start.

        Returns:
            (order, how many of it are the rank's own crops before the repeats).

        Raises:
            TrainingDataError: Another rank has crops to train on and this one has none.
        """
        n = len(order)
        if not self.enabled:
            return order, n
        longest = int(self._all_reduce([n], dist.ReduceOp.MAX)[0])
        if n == 0 and longest > 0:
            raise TrainingDataError(f"rank {self.rank} has no training crops in a chunk: give "
                                    f"--chunk-images at least the number of processes")
        return np.resize(order, longest), n

    def agree_sums(self, state: dict, before: dict, keys: tuple[str, ...]) -> None:
        """Make ``state[key]`` for each key the sum over ranks of what was added since ``before``."""
        if not self.enabled:
            return
        added = self._all_reduce([state[k] - before[k] for k in keys], dist.ReduceOp.SUM)
        for k, v in zip(keys, added):
            state[k] = before[k] + (int(round(v)) if isinstance(before[k], int) else float(v))

    def combine(self, ev: dict) -> dict:
        """Join the ranks' :func:`twin.train.evaluate.evaluate` results on their shares of a set.

        Counts and confusion matrices are summed; the loss is the mean over all crops. ``pred``
        stays this rank's own.
        """
        if not self.enabled:
            return ev
        confusion = np.asarray(ev["confusion"], np.float64)
        loss_sum = ev["loss"] * ev["n"] if ev["n"] else 0.0
        flat = self._all_reduce([ev["n"], ev["errors"], loss_sum, *confusion.ravel()],
                                dist.ReduceOp.SUM)
        n, errors = int(round(flat[0])), int(round(flat[1]))
        out = dict(ev)
        out.update(n=n, errors=errors,
                   accuracy=(n - errors) / n if n else float("nan"),
                   loss=float(flat[2]) / n if n else float("nan"),
                   confusion=np.rint(flat[3:]).astype(np.int64).reshape(confusion.shape).tolist())
        return out

    def total(self, n: int) -> int:
        """The sum of ``n`` over the ranks."""
        if not self.enabled:
            return n
        return int(round(self._all_reduce([n], dist.ReduceOp.SUM)[0]))


#: The single process: no process group, nothing split, nothing summed.
SINGLE = Context()


def from_environment(environ: dict | None = None) -> Context:
    """The rank torchrun gave this process (``WORLD_SIZE``, ``RANK``, ``LOCAL_RANK``).

    Without ``WORLD_SIZE``, or with one process, :data:`SINGLE`.
    """
    env = os.environ if environ is None else environ
    world = int(env.get("WORLD_SIZE", "1") or 1)
    if world <= 1:
        return SINGLE
    rank = int(env["RANK"])
    return Context(world_size=world, rank=rank, local_rank=int(env.get("LOCAL_RANK", rank)))
