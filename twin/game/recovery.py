"""After a failed grasp: the robot looks at the board, and tries the move again when it may.

A grasp fails when the fingers close on nothing, stop on something else, or the piece slips on
the way (:mod:`twin.robot.grasp_check`); :func:`twin.robot.move.execute_move` has then opened
the hand and brought the arm back to its start pose. What the robot does next is decided from
what it sees, never from the truth:

1. It reads the board from the ready view (:func:`twin.game.perceive.perceive`, from the position
   before the move, "nothing moved" among the candidates).
2. The board shows the move done (a piece that slipped on its way and dropped upright on its
   target square): the move stands; the fresh look that verifies every robot move follows.
3. The board shows the position before the move and the grasp that failed was the move's first
   (nothing has moved yet, or a piece nudged still stands on its square): the robot looks at the
   piece with its hand camera (:func:`twin.closedloop.recentre.recentre`, through the errors of
   its own calibration) and tries the move again, its grasp point where the look found the
   piece. A look that does not find the piece standing halts.
4. Anything else (a piece knocked over, a capture left half done, an unsure reading) halts, with
   what the board shows: what the operator would be asked.

At most :data:`MAX_REGRASPS` tries again per move. Every attempt is recorded
(:func:`recover`'s list), its grasps counted with the move's.
"""

from __future__ import annotations

from dataclasses import dataclass

import chess
import numpy as np

from twin.core.plan import plan_move
from twin.game.perceive import perceive
from twin.perception.legality import MoveFound, NoChange

#: How many times a move is tried again after failed grasps.
MAX_REGRASPS = 2


@dataclass
class HandLook:
    """The robot's means of looking at one piece with its hand camera.

    Attributes:
        scene: The simulated world.
        draw: The errors of the robot's calibration (:class:`twin.closedloop.error_model.
            ErrorDraw`; the same draw its localization was made through).
        rng: The depth noise's generator.
        renderer: A renderer of the scene (made at the first look when None).
        hand_yaw: The hand's yaw at the hover pose (rad; from a hover capture taken at the
            first look when None).
        camera_from_tcp: World vector from the TCP to the camera at that yaw (m; likewise).
        gripper: The robot's model of its gripper, when it checks its calibration on it (the
            look then finds the piece through the corrected camera, as the recalibrated belief
            it plans from; :mod:`twin.closedloop.finger_check`); None: it does not.
    """

    scene: object
    draw: object
    rng: np.random.Generator
    renderer: object = None
    hand_yaw: float | None = None
    camera_from_tcp: np.ndarray | None = None
    gripper: object = None

    def look(self, runner, world, step, name: str):
        """Go over the piece the robot believes ``name`` is and look (a
        :class:`twin.closedloop.recentre.Look`)."""
        from twin.closedloop.recentre import recentre

        if self.renderer is None:
            from twin.scenes.render import SceneRenderer

            self.renderer = SceneRenderer(self.scene)
        if self.hand_yaw is None or self.camera_from_tcp is None:
            from twin.closedloop.belief import HoverCapture

            capture = HoverCapture.take(self.scene, self.renderer, size=(64, 36))
            self.hand_yaw, self.camera_from_tcp = capture.hand_yaw, capture.camera_from_tcp
        offset = world.commanded_offset() + runner.arm_error
        return recentre(runner, self.renderer, self.draw, world, step, name, offset, self.rng,
                        self.hand_yaw, self.camera_from_tcp, self.gripper)

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()


def failed_step(report) -> int | None:
    """Return the index of the step whose grasp failed (None: no grasp failed)."""
    for index, step in enumerate(report.steps):
        if step.grasp is not None and not step.grasp.success:
            return index
    return None


def _done_anyway(table, board: chess.Board, move: chess.Move, steps, report, index: int,
                 before: dict) -> None:
    """The board shows the move done: book the failed step as done and verify from the truth."""
    from twin.robot.move import verify_move

    table.registry.apply(steps[index], report.steps[index].piece)
    verify_move(table.runner, report, board, move, table.registry, before,
                {s.piece for s in report.steps})


def recover(table, board: chess.Board, move: chess.Move, report, before: dict):
    """Look and try again after failed grasps (see the module docstring).

    Args:
        table: The game's :class:`twin.game.turn.Table` (its ``hand`` may be None: no look at
            the piece, the move is tried again at the same belief).
        board: The position before the move.
        move: The move.
        report: The failed attempt's :class:`twin.robot.move.MoveReport`.
        before: The pieces' positions before the first attempt (for the verification).

    Returns:
        (the last attempt's report, what the robot saw and decided after each failed one: a
        dict each, with the steps of those it tried again after).
    """
    from twin.robot.move import execute_move

    steps = plan_move(board, move)
    attempts: list[dict] = []
    while len(attempts) < MAX_REGRASPS:
        index = failed_step(report)
        if index is None:
            break
        attempt = {"error": report.error, "failed_step": report.steps[index].step}
        attempts.append(attempt)
        seen = perceive(board, table.read)
        attempt["board_look"] = seen.to_dict()
        outcome = seen.outcome
        if isinstance(outcome, MoveFound) and outcome.move == move \
                and index == len(report.steps) - 1 == len(steps) - 1:
            attempt["decision"] = "the board shows the move done: it stands"
            _done_anyway(table, board, move, steps, report, index, before)
            break
        if not (isinstance(outcome, NoChange) and index == 0):
            attempt["decision"] = "halt: the board does not show the position before the move"
            report.error += f"; then the board read {seen.recognized or 'nothing sure'}"
            break
        step = steps[0]
        name = table.registry.name_for(step)
        world = table.world
        if table.hand is not None:
            piece = table.hand.look(table.runner, world, step, name)
            attempt["piece_look"] = piece.to_dict()
            if not piece.found:
                attempt["decision"] = "halt: the hand camera does not find the piece standing"
                report.error += "; then the hand camera did not find the piece standing"
                table.runner.go_home()
                break
            world = world.with_piece(name, piece.xy)
        attempt["decision"] = "try again"
        attempt["steps"] = [s.to_dict() for s in report.steps]  # the last report's are the move's
        report = execute_move(table.runner, board, move, registry=table.registry, world=world,
                              before=before)
    return report, attempts
