"""One ply of the game: the human's move seen and judged, or the robot's move thought and made.

:func:`human_turn`: the simulated human sets a move down (:mod:`twin.game.human`); the robot
looks (:mod:`twin.game.perceive`: the recognized change, never the truth), evaluates the
position it recognized (and, at the same depth, the one the human faced), and gestures by the
SPEC's rule (:func:`twin.game.reaction.reaction`,
performed with :func:`twin.robot.gestures.perform`). The truth only scores: a recognized move
that is not the move the human made is an *undetected perception error*.

:func:`robot_turn`: the engine's search, the move carried out in physics from the robot's
belief (:func:`twin.robot.move.execute_move`), its verification from a fresh look (did the
board end where the robot meant it to?), and the explanation of the move.

Each returns the ply's log record (:mod:`twin.game.record`) and, when the game must stop, why.
"""

from __future__ import annotations

import time as wallclock
from dataclasses import dataclass

import chess
import numpy as np

from twin.core import movecode
from twin.game.perceive import Perception, perceive
from twin.perception.legality import Halt, MoveFound
from twin.robot.move import move_kind


@dataclass
class Table:
    """What a turn works with: the scene's machinery, the engines, the robot's belief.

    Attributes:
        runner: The robot (:class:`twin.robot.runner.MotionRunner`); ``runner.scene`` is the
            simulated world.
        registry: Which body stands where (the scene's bookkeeping, kept by both hands).
        world: The robot's belief it plans its motion from.
        engine: The robot's engine.
        read: The robot's perception: ``read(attempt, previous, moved)`` -> the placement it
            sees (None: unsure; see :func:`twin.game.perceive.perceive`).
        human: The simulated human (None when the robot plays both sides).
        explainer: Explains the robot's moves (``explain(prompt_dict) -> str``).
        depth: The robot's search depth (None: the engine's default).
        gestures: Whether the robot gestures after the human's moves.
        truth: The oracle's reader, which scores what ``read`` saw (None: ``read`` is it).
        speaker: Speaks each explanation (:class:`twin.game.speech.Speaker`; None: text only).
        hand: The robot's look at one piece after a failed grasp
            (:class:`twin.game.recovery.HandLook`; None: it tries again at the same belief).
    """

    runner: object
    registry: object
    world: object
    engine: object
    read: object
    human: object = None
    explainer: object = None
    depth: int | None = None
    gestures: bool = True
    truth: object = None
    speaker: object = None
    hand: object = None


def _base(ply: int, board: chess.Board, side_kind: str) -> dict:
    return {"ply": ply, "side": "white" if board.turn == chess.WHITE else "black",
            "side_kind": side_kind, "fen_before": board.fen()}


def _move_facts(board: chess.Board, move: chess.Move) -> dict:
    code = movecode.encode(board, move)
    return {"uci": move.uci(), "san": board.san(move), "code": str(code),
            "kind": move_kind(board, move, code), "capture": board.is_capture(move)}


def human_turn(table: Table, board: chess.Board, ply: int, rng: np.random.Generator
               ) -> tuple[dict, str | None]:
    """Play the human's ply on ``board`` (pushed when the robot recognized a move)."""
    from twin.game.reaction import reaction
    from twin.robot.gestures import perform

    wall, sim = wallclock.perf_counter(), table.runner.time
    scene = table.runner.scene
    record = _base(ply, board, "human")
    # The gesture compares evaluations of like depth: the position the human faces, now.
    before = table.engine.evaluate(board)
    done = table.human.play(scene, table.runner.executor, table.registry, board, rng)
    truth = board.copy(stack=False)
    truth.push(done.move)
    record["move"] = _move_facts(board, done.move)
    record["human"] = done.to_dict()
    record["true_placement"] = truth.board_fen()
    # The human's turn is over (the real robot looks when its partner has moved): the board
    # has changed, so "nothing moved" is no reading to choose.
    seen: Perception = perceive(board, table.read, moved=True)
    record["perception"] = seen.to_dict()
    if getattr(table.read, "last", None):
        record["perception"]["last_capture"] = table.read.last
    record["recognized_placement"] = seen.recognized
    timing = {"detection_s": round(seen.seconds, 4), "evaluation_s": 0.0,
              "evaluation_before_s": round(before.seconds, 4)}
    record["timing"] = timing
    halted = None
    outcome = seen.outcome
    if isinstance(outcome, MoveFound):
        record["undetected_perception_error"] = outcome.move != done.move
        board.push(outcome.move)
        after = table.engine.evaluate(board)
        timing["evaluation_s"] = round(after.seconds, 4)
        record["evaluation_before"] = before.as_dict()
        record["evaluation"] = after.as_dict()
        gesture = reaction(before, after, board.turn)
        record["gesture"] = gesture
        if gesture and table.gestures:
            report = perform(table.runner, gesture)
            record["gesture_report"] = report.to_dict()
    else:
        record["undetected_perception_error"] = False
        halted = (outcome.reason if isinstance(outcome, Halt)
                  else "the robot saw no change on the board after the human's turn")
        record["halt"] = halted
    record["fen_after"] = board.fen()
    timing["simulated_s"] = round(table.runner.time - sim, 3)
    timing["wall_s"] = round(wallclock.perf_counter() - wall, 3)
    return record, halted


def robot_turn(table: Table, board: chess.Board, ply: int) -> tuple[dict, str | None]:
    """Think, move in physics, verify and explain the robot's ply (``board`` pushed on success)."""
    from twin.game.recovery import recover
    from twin.kinematics.errors import UnreachablePoseError
    from twin.robot.move import MoveReport, execute_move
    from twin.robot.verify import piece_positions

    wall, sim = wallclock.perf_counter(), table.runner.time
    record = _base(ply, board, "robot")
    move, evaluation = table.engine.best_move(board, depth=table.depth)
    record["evaluation"] = evaluation.as_dict()
    facts = _move_facts(board, move)
    text = _explain(table, board, move, evaluation)
    start, start_sim = wallclock.perf_counter(), table.runner.time
    before = piece_positions(table.runner.scene)
    try:
        report = execute_move(table.runner, board, move, registry=table.registry,
                              world=table.world)
        # A failed grasp: look, and try again where the board allows (twin.game.recovery).
        report, attempts = recover(table, board, move, report, before)
    except UnreachablePoseError as exc:  # no plan (the arm stays where it was): a halt
        report = MoveReport(board.fen(), move.uci(), facts["code"], facts["kind"],
                            error=f"the move cannot be planned: {exc}")
        attempts = []
    execution = wallclock.perf_counter() - start
    execution_sim = table.runner.time - start_sim
    tried = [g["success"] for a in attempts for s in a.get("steps", ()) if (g := s["grasp"])]
    facts.update(code=report.code, kind=report.kind,
                 grasps=tried + [bool(s.grasp and s.grasp.success) for s in report.steps],
                 steps=[s.to_dict() for s in report.steps], success=report.success,
                 error=report.error)
    if attempts:
        facts["regrasps"] = attempts
    record["move"] = facts
    record["explanation"] = text
    if text and table.speaker is not None:
        record["speech"] = {"sentences": table.speaker.say(text),
                            "wav": [p.name for p in table.speaker.flush()]}
    expected = board.copy(stack=False)
    expected.push(move)
    # The fresh look: which position one move from the robot's own can the board show?
    check = perceive(board, table.read)
    seen = check.recognized
    record["verification_look"] = check.to_dict()
    if getattr(table.read, "last", None):
        record["verification_look"]["last_capture"] = table.read.last
    look = check.seconds
    true = (table.truth or table.read)(0).board_fen()
    record["true_placement"] = true
    record["recognized_placement"] = seen
    # A piece set down on its square, upright, but further off its centre than the place
    # tolerance, a neighbour pushed that still stands on its own, or a captured piece that
    # bounced out of the box onto the table: the board still shows the position meant, as the
    # real robot would see it, so the game goes on (the look decides) and the faults are
    # recorded; anything else that the truth finds wrong halts.
    holds = bool(report.verification and report.verification.position_holds)
    record["verified"] = bool((report.success or holds) and seen == expected.board_fen())
    record["verification"] = report.verification.to_dict() if report.verification else None
    # The look says the move is done while the board is not as the robot meant it.
    record["undetected_perception_error"] = seen == expected.board_fen() != true
    halted = None
    if holds:
        faults = report.verification.to_dict()
        record["off_centre_mm"] = faults["off_centre_mm"]
        record["pushed_mm"] = faults["displaced_mm"]
        record["outside_box_mm"] = faults["outside_box_mm"]
    if not (report.success or holds):
        halted = f"the robot's move {report.code} failed: {report.error}"
    elif not record["verified"]:
        halted = (f"the board reads {seen or 'nothing sure'} after the robot's move, not "
                  f"{expected.board_fen()}"
                  + (f" ({check.outcome.reason})" if isinstance(check.outcome, Halt) else ""))
    if halted:
        record["halt"] = halted
    else:
        board.push(move)
    record["fen_after"] = board.fen()
    record["timing"] = {"search_s": round(evaluation.seconds, 4),
                        "verification_look_s": round(look, 4),
                        "execution_s": round(execution, 3),
                        "execution_sim_s": round(execution_sim, 3),
                        "simulated_s": round(table.runner.time - sim, 3),
                        "wall_s": round(wallclock.perf_counter() - wall, 3)}
    return record, halted


def _explain(table: Table, board: chess.Board, move: chess.Move, evaluation) -> str | None:
    """The explanation of the robot's move, from the engine's line and the game so far."""
    if table.explainer is None:
        return None
    from twin.game.prompt import prompt

    data = prompt("explain the move", board, move, evaluation, list(evaluation.pv),
                  list(board.move_stack))
    return table.explainer.explain(data)
