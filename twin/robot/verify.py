"""Check a move from the simulator's truth: which body stands on which square, and how.

After a move, :func:`verify_position` compares the simulated pieces with the position python-chess
gives after the move:

* every square of the expected position holds the body the robot put there (read from the
  bodies' xy), of the right piece, and no other square holds one;
* every piece on the board stands upright (within
  :data:`~twin.core.motion_config.UPRIGHT_TOLERANCE_DEG`);
* a piece the move handled ends within :data:`~twin.core.motion_config.PLACE_TOLERANCE` of its
  square's centre (per axis);
* no piece the move did not handle (on the board or in the reserve) moved further than
  :data:`~twin.core.motion_config.DISPLACEMENT_TOLERANCE`;
* captured pieces lie in the capture box (one that bounced out but lies off the squares, on the
  table, is recorded in ``outside_box_mm``: it spoils nothing the board shows).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import chess
import numpy as np

from twin import config
from twin.board_geometry import square_at_board, square_centre_board, world_to_board
from twin.core import motion_config
from twin.robot.registry import PieceRegistry
from twin.scenes.builder import TwinScene


@dataclass
class Verification:
    """The outcome of checking a position in the simulator.

    Attributes:
        success: Whether every check passed.
        problems: What is wrong, one sentence each.
        placement_errors_mm: Handled piece -> largest per-axis offset from its square's centre.
        displaced_mm: Piece not handled -> how far it moved, for those beyond the tolerance.
        max_displacement_mm: The largest movement of a piece not handled.
        off_centre_mm: Handled piece on its target square beyond the place tolerance -> its
            offset (each is also one of ``problems``).
        outside_box_mm: Captured piece that lies outside the capture box but over no square ->
            its distance from the box's centre (each is also one of ``problems``).
    """

    success: bool
    problems: list[str] = field(default_factory=list)
    placement_errors_mm: dict[str, float] = field(default_factory=dict)
    displaced_mm: dict[str, float] = field(default_factory=dict)
    max_displacement_mm: float = 0.0
    off_centre_mm: dict[str, float] = field(default_factory=dict)
    outside_box_mm: dict[str, float] = field(default_factory=dict)

    @property
    def position_holds(self) -> bool:
        """Whether, for all its problems, the board still shows the position meant: every
        problem is a piece set down beyond the place tolerance from its square's centre, or one
        pushed beyond the displacement tolerance, each still upright on its own square, or a
        captured piece that lies beside the capture box, over no square."""
        faults = len(self.off_centre_mm) + len(self.displaced_mm) + len(self.outside_box_mm)
        return bool(self.problems) and len(self.problems) == faults

    def to_dict(self) -> dict:
        """Return a JSON-ready dict."""
        return {
            "success": self.success,
            "problems": self.problems,
            "placement_errors_mm": {k: round(v, 2) for k, v in self.placement_errors_mm.items()},
            "displaced_mm": {k: round(v, 2) for k, v in self.displaced_mm.items()},
            "max_displacement_mm": round(self.max_displacement_mm, 2),
            "off_centre_mm": {k: round(v, 2) for k, v in self.off_centre_mm.items()},
            "outside_box_mm": {k: round(v, 2) for k, v in self.outside_box_mm.items()},
        }


def piece_positions(scene: TwinScene) -> dict[str, np.ndarray]:
    """Return placement name -> world position of every piece body now."""
    return {p.name: scene.piece_pose(p.name)[0] for p in scene.placements}


def tilt_deg(rotation: np.ndarray) -> float:
    """Return the tilt (deg) of a body's vertical axis from the world's vertical."""
    return math.degrees(math.acos(float(np.clip(rotation[2, 2], -1.0, 1.0))))


def in_capture_box(position: np.ndarray) -> bool:
    """Return whether a world position lies inside the capture box."""
    sx, sy, sz = config.CAPTURE_BOX_SIZE
    cx, cy = config.CAPTURE_BOX_CENTRE
    return abs(position[0] - cx) < sx / 2 and abs(position[1] - cy) < sy / 2 and position[2] < sz


def verify_position(
    scene: TwinScene,
    registry: PieceRegistry,
    expected: chess.Board,
    before: dict[str, np.ndarray],
    handled: set[str],
    pose: config.BoardPose | None = None,
) -> Verification:
    """Check the simulated pieces against the expected position (see the module docstring).

    Args:
        scene: The scene after the move.
        registry: Where the robot put each body (updated by the move's steps).
        expected: The position after the move (python-chess).
        before: Piece positions before the move (:func:`piece_positions`).
        handled: Placement names of the pieces the move's steps handled.
        pose: The board's pose (default: the scene's).
    """
    pose = pose or scene.config.board_pose
    result = Verification(success=True)
    problems = result.problems
    if registry.piece_map() != expected.piece_map():
        problems.append("the robot's bookkeeping does not match the position after the move")
    on_board_names = set(registry.on_board.values())
    seen: dict[chess.Square, str] = {}
    for place in scene.placements:
        name = place.name
        pos, rot = scene.piece_pose(name)
        xy_board = world_to_board(pos, pose)[:2]
        square = square_at_board(xy_board)
        on_surface = abs(pos[2] - pose.z) < 0.01
        if name in on_board_names:
            target = next(sq for sq, n in registry.on_board.items() if n == name)
            if square != target or not on_surface:
                where = chess.square_name(square) if square is not None and on_surface else "off the board"
                problems.append(f"{name} should stand on {chess.square_name(target)} but is {where}")
            tilt = tilt_deg(rot)
            if tilt > motion_config.UPRIGHT_TOLERANCE_DEG:
                problems.append(f"{name} is tilted by {tilt:.0f} deg")
            if square is not None and on_surface:
                if square in seen:
                    problems.append(f"{name} and {seen[square]} share {chess.square_name(square)}")
                seen[square] = name
            if name in handled and square == target:
                offset = np.abs(xy_board - square_centre_board(target))
                err = float(offset.max())
                result.placement_errors_mm[name] = err * 1000
                if err > motion_config.PLACE_TOLERANCE:
                    result.off_centre_mm[name] = err * 1000
                    problems.append(f"{name} stands {err * 1000:.1f} mm off the centre of "
                                    f"{chess.square_name(target)}")
        elif name in registry.captured:
            if not in_capture_box(pos):
                where = ("off the squares" if square is None
                         else "over " + chess.square_name(square))
                problems.append(f"captured {name} is not in the capture box ({where})")
                if square is None:
                    result.outside_box_mm[name] = 1000 * float(
                        np.hypot(*(pos[:2] - np.asarray(config.CAPTURE_BOX_CENTRE))))
        elif square is not None and on_surface:
            problems.append(f"{name} is on {chess.square_name(square)}, where no piece belongs")
        # A captured piece need only stay in the capture box: those dropped after it land on
        # it and push it about there.
        if name not in handled and name in before and name not in registry.captured:
            moved = float(np.linalg.norm(pos - before[name]))
            result.max_displacement_mm = max(result.max_displacement_mm, moved * 1000)
            if moved > motion_config.DISPLACEMENT_TOLERANCE:
                result.displaced_mm[name] = moved * 1000
                problems.append(f"{name} was pushed {moved * 1000:.1f} mm")
    result.success = not problems
    return result
