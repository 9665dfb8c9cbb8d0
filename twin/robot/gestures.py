"""The robot's gestures towards the human player: nod, shake, look at them, look away.

The real robot (SPEC "Engine and interaction" and its code's ``LOOK_AT_HUMAN``, ``LOOK_AWAY``,
``ROTATE_LEFT`` / ``ROTATE_RIGHT`` poses) gestures with its hand, from its low camera pose, by
turning the wrist joints: looking at the human raises the camera (joint 6 by about 0.35 rad),
looking away turns it aside (joint 5 by about -0.5 rad), and rotating the hand about its axis
(joint 7 by about +-0.34 rad) pans it. The twin's gestures are sequences of such wrist offsets
from the arm's start pose (the ``ready`` view), each reached by a ruckig joint move and held a
moment, returning to the start pose at the end:

* ``nod``: the camera dips and rises twice (joint 6);
* ``shake``: the hand turns left and right twice (joint 7);
* ``look``: the camera rises towards the human, holds, comes back;
* ``away``: the camera turns aside, holds, comes back.
"""

from __future__ import annotations

import time as wallclock
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from twin.robot.errors import UnknownGestureError

if TYPE_CHECKING:  # the runner loads MuJoCo: the gesture names are checked without it
    from twin.robot.runner import MotionRunner

#: Gesture name -> (joint index 0-6, offset from the start pose in rad, hold in s) keyframes.
GESTURES: dict[str, tuple[tuple[int, float, float], ...]] = {
    "nod": ((5, -0.25, 0.05), (5, 0.10, 0.05), (5, -0.25, 0.05), (5, 0.10, 0.05)),
    "shake": ((6, 0.34, 0.05), (6, -0.34, 0.05), (6, 0.34, 0.05), (6, -0.34, 0.05)),
    "look": ((5, 0.35, 1.0),),
    "away": ((4, -0.50, 1.0),),
}
#: Joint tracking error (rad) above which a gesture is reported as not carried out.
TRACKING_TOLERANCE = 0.02


@dataclass
class GestureReport:
    """What a gesture did.

    Attributes:
        name: The gesture.
        success: Whether the arm followed it and nothing in the scene moved.
        duration: Simulated time (s).
        max_tracking_error: Largest arm joint error against the reference (rad).
        disturbed: Pieces that moved by more than 1 mm.
        simulation_wall: Wall time (s).
    """

    name: str
    success: bool
    duration: float
    max_tracking_error: float
    disturbed: list[str] = field(default_factory=list)
    simulation_wall: float = 0.0

    def to_dict(self) -> dict:
        """Return a JSON-ready dict."""
        return {"gesture": self.name, "success": self.success,
                "duration_s": round(self.duration, 3),
                "max_tracking_error_rad": round(self.max_tracking_error, 4),
                "disturbed": self.disturbed, "simulation_wall_s": round(self.simulation_wall, 3)}


def keyframes(name: str, start: np.ndarray) -> list[tuple[np.ndarray, float]]:
    """Return the (arm configuration, hold) keyframes of a gesture, ending at the start pose.

    Raises:
        UnknownGestureError: For a name not in :data:`GESTURES`.
    """
    if name not in GESTURES:
        raise UnknownGestureError(f"unknown gesture {name!r}: choose one of {', '.join(GESTURES)}")
    frames = []
    for joint, offset, hold in GESTURES[name]:
        q = np.array(start, dtype=float)
        q[joint] += offset
        frames.append((q, hold))
    frames.append((np.array(start, dtype=float), 0.0))
    return frames


def perform(runner: "MotionRunner", name: str) -> GestureReport:
    """Perform a gesture in physics from the arm's current pose and report it.

    Raises:
        UnknownGestureError: For an unknown gesture.
    """
    from twin.robot.trajectory import joint_move
    from twin.robot.verify import piece_positions

    frames = keyframes(name, runner.executor.arm_q())
    before = piece_positions(runner.scene)
    start = runner.time
    wall = wallclock.perf_counter()
    worst = 0.0
    ex = runner.executor
    for q, hold in frames:
        traj = joint_move(ex.arm_q(), q, runner.limits, ex.dt)
        for k in range(1, len(traj.q)):
            ex.step(traj.q[k], traj.qd[k])
            worst = max(worst, float(np.abs(ex.arm_q() - traj.q[k]).max()))
        ex.hold(hold)
    after = piece_positions(runner.scene)
    disturbed = [n for n in before if np.linalg.norm(after[n] - before[n]) > 1e-3]
    return GestureReport(name, worst < TRACKING_TOLERANCE and not disturbed, runner.time - start,
                         worst, disturbed, wallclock.perf_counter() - wall)
