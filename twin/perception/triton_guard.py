"""Keep triton out of a process that renders through Mesa: call before importing torch(vision).

Every module that imports torchvision (:mod:`twin.perception.networks`, :mod:`twin.train.models`)
calls :func:`keep_triton_off_mesa_llvm` first, and so do the packages and modules that import
torch (:mod:`twin.train`, :mod:`twin.perception.classifier`). Nothing here imports torch.
"""

import sys as _sys

__all__ = ["keep_triton_off_mesa_llvm"]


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
