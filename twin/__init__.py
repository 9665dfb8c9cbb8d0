"""chess-twin: a MuJoCo digital twin of the OpenChessRobot."""

import os as _os

# MuJoCo chooses its GL back end at import time: render off-screen through EGL unless the user
# chose otherwise (Mesa's software EGL on a server, the GPU's EGL on a GPU node).
_os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
