"""The chess core (move codes, hop decisions, plans, grasp geometry) loads no heavy library."""

from __future__ import annotations

import subprocess
import sys

CHESS_CORE = ["twin.core.movecode", "twin.core.hop", "twin.core.plan", "twin.core.grasp_geometry",
              "twin.core.motion_config", "twin.core.piece_shapes", "twin.core.piece_collision",
              "twin.core.gripper_shape"]
HEAVY = ("mujoco", "trimesh", "torch", "cv2", "shapely")


def test_importing_the_chess_core_loads_no_heavy_library() -> None:
    code = ("import importlib, sys\n"
            f"for m in {CHESS_CORE!r}: importlib.import_module(m)\n"
            f"print(','.join(k for k in {HEAVY!r} if k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         timeout=60)
    assert out.stdout.strip() == ""


def test_the_check_sees_a_heavy_import() -> None:
    """The same check reports trimesh once the mesh side is imported (it can fail)."""
    code = ("import sys, twin.assets.pieces\n"
            "print('trimesh' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         timeout=60)
    assert out.stdout.strip() == "True"
