"""What the robot sees on the board at its turn, checked as the real robot checks it.

:func:`read_placement` is the ``oracle`` perception: the placement read from the physics state
(each piece body on the board surface, upright, on the square under its axis), the truth. It
serves fast runs and tests, and scores every other perception: a placement the robot
recognized is compared with it.

:func:`perceive` applies the real robot's two-step check (:mod:`twin.perception.legality`) to
what a reader saw: first a valid position (else *retry*: read again, up to
:data:`MAX_RETRIES` times, then halt with the reasons), then one legal move from the previous
position (:class:`~twin.perception.legality.MoveFound`; nothing changed:
:class:`~twin.perception.legality.NoChange`; anything else: *halt*, with what the operator
would be asked). An oracle that reads the same placement again gives the same verdict, so its
retries end quickly in a halt.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable
from dataclasses import dataclass, field

import chess

from twin.board_geometry import square_at_board, world_to_board
from twin.perception.legality import (Halt, MoveFound, NoChange, Retry, check_position,
                                      differing_squares, explain_change, placement_to_board)
from twin.robot.verify import tilt_deg
from twin.scenes.builder import TwinScene

#: Readings after a failed step 1 before the robot halts (the real robot: the side views, then
#: another exposure; :data:`twin.game.sight.READINGS`).
MAX_RETRIES = 3
#: A piece tilted further than this lies down: it is not standing on its square (deg).
STANDING_TILT_DEG = 30.0
#: A piece whose base is this close to the board's surface stands on the board (m).
ON_SURFACE = 0.01

PERCEPTIONS = ("oracle",)


def read_placement(scene: TwinScene) -> chess.BaseBoard:
    """Return the placement of the pieces standing on the board now (the simulator's truth).

    A square under two standing pieces shows the one read last (such a board fails the
    check's count of pieces or halts its move search; the reading itself does not judge).
    """
    pose = scene.config.board_pose
    board = chess.BaseBoard(None)
    for place in scene.placements:
        pos, rot = scene.piece_pose(place.name)
        if abs(pos[2] - pose.z) > ON_SURFACE or tilt_deg(rot) > STANDING_TILT_DEG:
            continue
        square = square_at_board(world_to_board(pos, pose)[:2])
        if square is not None:
            board.set_piece_at(square, place.piece)
    return board


@dataclass
class Perception:
    """One turn's look at the board.

    Attributes:
        outcome: :class:`MoveFound`, :class:`NoChange` or :class:`Halt`.
        recognized: The placement the robot read last (first FEN field).
        readings: How many times it read the board (1 + retries).
        retry_reasons: Why step 1 rejected each reading that was retried.
        seconds: Wall time of the readings and checks (s).
    """

    outcome: MoveFound | NoChange | Halt
    recognized: str
    readings: int = 1
    retry_reasons: list[list[str]] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def retries(self) -> int:
        return self.readings - 1

    def to_dict(self) -> dict:
        """Return a JSON-ready dict."""
        outcome = self.outcome
        data = {"outcome": type(outcome).__name__, "recognized": self.recognized,
                "retries": self.retries, "retry_reasons": self.retry_reasons,
                "seconds": round(self.seconds, 4)}
        if isinstance(outcome, Halt):
            data["halt_reason"] = outcome.reason
        if isinstance(outcome, MoveFound):
            data["uci"], data["san"] = outcome.move.uci(), outcome.san
        return data


def perceive(previous: chess.Board,
             read: Callable[..., chess.BaseBoard | None],
             max_retries: int = MAX_RETRIES, moved: bool = False) -> Perception:
    """Read the board (``read(attempt, previous, moved)``, attempt 0, 1, ...) and check it
    against ``previous``.

    A reader may use ``previous`` (the robot's own last position) to choose among the positions
    one move can reach (:mod:`twin.perception.successor`), and ``moved`` (the human's turn is
    over: the board *has* changed, so "nothing moved" is no candidate); it returns None when its
    image does not say clearly which, and that reading is retried like one that step 1 rejects.
    """
    start = wallclock.perf_counter()
    reasons: list[list[str]] = []
    outcome: MoveFound | NoChange | Halt
    attempt = 0
    while True:
        placement = read(attempt, previous, moved)
        if placement is None:  # the reader could not tell which position the board shows
            reason = (getattr(read, "last", None) or {}).get("successor", {}).get(
                "reason", "the reading was unsure")
            reasons.append([reason])
            if attempt >= max_retries:
                outcome = Halt(f"no reading was sure after {attempt + 1} readings: {reason}", ())
                text = ""
                break
            attempt += 1
            continue
        text = placement.board_fen()
        if text == previous.board_fen():
            outcome = NoChange()
            break
        check = check_position(placement_to_board(placement, previous=previous))
        if not isinstance(check, Retry):
            outcome = explain_change(previous, placement)
            break
        reasons.append(list(check.reasons))
        if attempt >= max_retries:
            outcome = Halt("the board read is not a valid position after "
                           f"{attempt + 1} readings: {'; '.join(check.reasons)}",
                           differing_squares(previous, placement))
            break
        attempt += 1
    return Perception(outcome, text, attempt + 1, reasons, wallclock.perf_counter() - start)


def oracle_reader(scene: TwinScene) -> Callable[..., chess.BaseBoard]:
    """Return the oracle's reader: the same truth at every attempt."""
    return lambda attempt, previous=None, moved=False: read_placement(scene)
