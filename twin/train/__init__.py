"""Training and fine-tuning of the occupancy and piece classifiers (torch).

Modules: :mod:`~twin.train.tasks` (classes and crops of each task), :mod:`~twin.train.models`
(architectures by name), :mod:`~twin.train.transforms` (crop preparation, Table B1
augmentation), :mod:`~twin.train.data` (crops streamed from the shards), :mod:`~twin.train.trainer`
(two-phase loop, resume), :mod:`~twin.train.cpu` (whether bf16 autocast pays on this CPU),
:mod:`~twin.train.checkpoint` (state dict + JSON),
:mod:`~twin.train.evaluate` (accuracy, confusion matrix), :mod:`~twin.train.finetune` (the
supplement's protocol), :mod:`~twin.train.commands` (``twin train``, ``twin finetune``).
"""

import sys as _sys


def keep_triton_off_mesa_llvm() -> None:
    """Stop torch from loading triton into a process that has already rendered through Mesa.

    Off-screen rendering on a CPU (``MUJOCO_GL=egl`` on Mesa's llvmpipe) loads Mesa's libLLVM;
    triton, which torchvision's import pulls in, carries another LLVM, and loading it next to
    Mesa's crashes the process (segmentation fault). A CPU run never needs triton (it compiles GPU
    kernels, and the twin does not use ``torch.compile``), so when libLLVM is already mapped,
    ``import triton`` is made to fail and torch goes on without it. A process that imports torch
    before it renders, or renders through a GPU driver, is left alone.
    """
    if "triton" in _sys.modules:
        return
    try:
        with open("/proc/self/maps") as f:
            mapped = f.read()
    except OSError:  # not Linux: no Mesa LLVM clash known
        return
    if "libLLVM" in mapped:
        _sys.modules["triton"] = None  # ``import triton`` now raises ImportError


keep_triton_off_mesa_llvm()
