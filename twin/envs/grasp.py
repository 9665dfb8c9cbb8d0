"""The grasp task: pick up one piece and lift it.

One white piece (default a pawn) stands alone on a square (default d4: away from the two ranks
nearest the robot, where the hand pointing down low brings the elbow to its limit), at its
centre or shifted as in the grasp benchmark (:mod:`twin.core.grasp_shifts`: ``halfway``, ``edge`` or millimetres,
in a direction), turned by a random yaw each episode (as the benchmark's trials). The arm starts
at the hover pose, the gripper open. Success: both fingers touch the piece and its base is
:data:`twin.envs.scoring.LIFT_HEIGHT` above the board (held and lifted); the piece knocked over
ends the episode with :data:`twin.envs.task.FAIL_REWARD`. Default step limit 150 actions (6 s at
25 Hz).

Options (beside the common ones of :mod:`twin.envs.options`): ``piece`` (``pawn``, ``knight``,
``bishop``, ``rook``, ``queen``, ``king``), ``square``, ``shift`` and ``direction`` (``left``,
``right``, ``up``, ``down``; needed with a shift).
"""

from __future__ import annotations

import chess
from twin.core.grasp_shifts import (PIECE_NAMES, Condition, ShiftError, check_on_board,
                                     shift_distance)
from twin.envs.errors import EnvError
from twin.envs.options import EnvOptions
from twin.envs.rig import build_rig
from twin.envs.task import ChessTask

#: The task's own options and their defaults.
OPTIONS = {"piece": "pawn", "square": "d4", "shift": "centre", "direction": None}


def condition(piece: str = "pawn", square: str = "d4", shift: str | float = "centre",
              direction: str | None = None) -> Condition:
    """Return the benchmark condition the options describe.

    Raises:
        EnvError: For an unknown piece, square, shift or direction, or a piece off the board.
    """
    if piece not in PIECE_NAMES:
        raise EnvError(f"grasp: piece={piece!r} is not one of {', '.join(PIECE_NAMES)}")
    if square not in chess.SQUARE_NAMES:
        raise EnvError(f"grasp: square={square!r} is not a square a1 ... h8")
    try:
        if shift_distance(shift, PIECE_NAMES[piece]) == 0.0:
            return Condition(piece, square, shift, "-")
        if direction is None:
            raise EnvError(f"grasp: shift={shift!r} needs a direction (left, right, up or down)")
        cond = Condition(piece, square, shift, direction)
        check_on_board(cond.chess_square, cond.offset(), cond.piece_type)  # checks the direction
    except ShiftError as exc:
        raise EnvError(f"grasp: {exc}") from None
    return cond


class GraspTask(ChessTask):
    """Pick the piece up (see the module docstring)."""

    name = "grasp"
    default_step_limit = 150

    def __init__(self, rig, options: EnvOptions, seed: int | None, cond: Condition) -> None:
        super().__init__(rig, options, rig.scene.placements[0].name, seed)
        self.condition = cond

    def succeeded(self) -> bool:
        return self.scoring.lifted()


def build(seed: int | None, options: EnvOptions, **task_options) -> GraspTask:
    """Return the grasp task for checked common options and the task's own options."""
    cond = condition(**{**OPTIONS, **task_options})
    board = chess.Board(None)
    board.set_piece_at(cond.chess_square, chess.Piece(cond.piece_type, chess.WHITE))
    rig = build_rig(board, {cond.chess_square: tuple(cond.offset())}, options)
    return GraspTask(rig, options, seed, cond)
