"""The robot's reaction to the human's move: the SPEC's gesture rule.

After the human moves, the robot compares its own win probability before and after
(SPEC, "Engine and interaction"): a human blunder that hands it 10 points or more makes it shake
its hand in disbelief, a smaller gift of 5 to 10 points makes it look at the human, and a good
move that costs it 5 points or more earns a nod. Mate scores and lopsided positions
(|cp| >= 3000) have no meaningful probability change, so the robot keeps still. The names are
those :func:`twin.robot.gestures.perform` carries out.
"""

from __future__ import annotations

import chess

from twin import config
from twin.game.engine import Evaluation


def _comparable(evaluation: Evaluation) -> bool:
    return (evaluation.mate is None and evaluation.cp is not None
            and abs(evaluation.cp) < config.GESTURE_MAX_CP)


def probability_change(before: Evaluation, after: Evaluation, robot: chess.Color
                       ) -> float | None:
    """The robot's win probability after minus before (percentage points), or None where the
    rule does not apply (a mate score or |cp| >= 3000 on either side)."""
    if not (_comparable(before) and _comparable(after)):
        return None
    return after.win_probability(robot) - before.win_probability(robot)


def reaction(before: Evaluation, after: Evaluation, robot: chess.Color) -> str | None:
    """The gesture for the human's move ("shake", "look", "nod"), or None for none.

    Args:
        before: Evaluation of the position before the human's move (White's point of view).
        after: Evaluation after it.
        robot: The colour the robot plays.
    """
    change = probability_change(before, after, robot)
    if change is None:
        return None
    if change >= config.GESTURE_SHAKE_GAIN:
        return "shake"
    if change >= config.GESTURE_LOOK_GAIN:
        return "look"
    if change <= -config.GESTURE_NOD_LOSS:
        return "nod"
    return None
