"""The move task: carry a piece from one square to another, among the position's other pieces.

The position (default the start position) stands on the board as ``twin move`` builds it; the
piece on ``source`` (default e7) is to be carried to the empty square ``target`` (default e5),
turned by a random yaw each episode. The arm starts at the hover pose, the gripper open.
Success: the piece stands upright on the target square, its axis within
:data:`~twin.core.motion_config.PLACE_TOLERANCE` of the centre (the tolerance of ``twin move``'s
verification), let go and at rest. Every other piece moved beyond the tolerance costs
:data:`twin.envs.task.DISTURB_PENALTY` once; any piece knocked over ends the episode with
:data:`twin.envs.task.FAIL_REWARD`. Default step limit 300 actions (12 s at 25 Hz).

The carry need not be a legal chess move (the task is the robot's, not the game's), but the
target must be empty: a capture is two carries.

Options (beside the common ones of :mod:`twin.envs.options`): ``fen`` (a FEN or
``"startpos"``), ``source`` and ``target`` (square names).
"""

from __future__ import annotations

import chess
from twin.envs.errors import EnvError
from twin.envs.options import EnvOptions
from twin.envs.rig import build_rig
from twin.envs.task import ChessTask
from twin.errors import InvalidFenError
from twin.scenes.placement import parse_fen

#: The task's own options and their defaults.
OPTIONS = {"fen": "startpos", "source": "e7", "target": "e5"}


def squares(board: chess.Board, source: str, target: str) -> tuple[chess.Square, chess.Square]:
    """Return the source and target squares, checked against the position.

    Raises:
        EnvError: For a name that is no square, an empty source, an occupied target.
    """
    for name, value in (("source", source), ("target", target)):
        if value not in chess.SQUARE_NAMES:
            raise EnvError(f"move: {name}={value!r} is not a square a1 ... h8")
    src, dst = chess.parse_square(source), chess.parse_square(target)
    if board.piece_at(src) is None:
        raise EnvError(f"move: source={source!r} is empty in the position")
    if board.piece_at(dst) is not None:
        raise EnvError(f"move: target={target!r} is occupied by "
                       f"{board.piece_at(dst).symbol()!r}; the target must be empty")
    return src, dst


class MoveTask(ChessTask):
    """Carry the piece to the target square (see the module docstring)."""

    name = "move"
    default_step_limit = 300

    def __init__(self, rig, options: EnvOptions, seed: int | None, source: chess.Square,
                 target: chess.Square) -> None:
        place = next(p for p in rig.scene.placements if p.square == source)
        super().__init__(rig, options, place.name, seed)
        self.source, self.target = source, target

    def succeeded(self) -> bool:
        return self.scoring.placed(self.target)


def build(seed: int | None, options: EnvOptions, **task_options) -> MoveTask:
    """Return the move task for checked common options and the task's own options."""
    values = {**OPTIONS, **task_options}
    try:
        board = parse_fen(str(values["fen"]))
    except InvalidFenError as exc:
        raise EnvError(f"move: fen: {exc}") from None
    source, target = squares(board, values["source"], values["target"])
    rig = build_rig(board, {}, options)
    return MoveTask(rig, options, seed, source, target)
