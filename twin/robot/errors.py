"""Typed exceptions of the robot: what the command line reports as one line (all are TwinErrors).

Some are a user's doing (a position no game reaches, an unknown gesture, a video that cannot be
written); the others stop a move in physics and are caught by :func:`twin.robot.move.execute_move`
and reported in its :class:`~twin.robot.move.MoveReport` (a grasp that fails, a blow-up).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from twin.errors import TwinError

if TYPE_CHECKING:
    from twin.robot.grasp_check import GraspOutcome


class UnreachablePositionError(TwinError, ValueError):
    """A position no game of chess can reach (python-chess's ``Board.status()`` is not valid)."""


class UnknownGestureError(TwinError, ValueError):
    """A gesture name the robot does not know."""


class VideoUnavailableError(TwinError, RuntimeError):
    """Video output was asked for but imageio / imageio-ffmpeg / an ffmpeg binary are missing."""


class VideoOptionError(TwinError, ValueError):
    """A ``--video`` path or ``--video-size`` the video writer cannot use."""


class PhysicsBlowUpError(TwinError, RuntimeError):
    """The simulation became unstable (non-finite state, a warning, or pieces flying)."""


class GraspFailedError(TwinError, RuntimeError):
    """The gripper did not get (or lost) the piece it was meant to move."""

    def __init__(self, outcome: "GraspOutcome") -> None:
        super().__init__(f"grasp of {outcome.piece} failed: {outcome.reason}")
        self.outcome = outcome
