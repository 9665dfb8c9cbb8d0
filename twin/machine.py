"""The machine facts a benchmark records beside its figures."""

from __future__ import annotations

import os
import platform
import sys
from pathlib import Path


def machine_info() -> dict:
    """Return the platform, Python, CPU model and count, 1-minute load and ``MUJOCO_GL``."""
    cpu = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        load = round(os.getloadavg()[0], 2)
    except OSError:
        load = None
    return {"platform": platform.platform(), "python": sys.version.split()[0], "cpu": cpu,
            "cpu_count": os.cpu_count(), "load_average_1m": load,
            "MUJOCO_GL": os.environ.get("MUJOCO_GL")}


def commit(root: str | os.PathLike | None = None) -> str | None:
    """Return the short commit of the checkout at ``root`` (default: this package's), with
    ``+dirty`` when tracked files have changed; None outside a git checkout."""
    import subprocess

    cwd = Path(root) if root is not None else Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=cwd, text=True,
                              capture_output=True, timeout=10)
        if head.returncode != 0 or not head.stdout.strip():
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=cwd, text=True, capture_output=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")

