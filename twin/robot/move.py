"""One chess move by the simulated robot, from the start pose back to it, verified and reported.

:func:`execute_move` checks that a game can reach the position
(:class:`~twin.robot.errors.UnreachablePositionError`) and that the move is legal in it
(:class:`~twin.errors.IllegalMoveError`), encodes it (:mod:`twin.core.movecode`), decomposes it
into steps (:func:`twin.core.plan.plan_move`), turns each step into a chain of waypoints
(:mod:`twin.robot.waypoints`) and plans every chain's joint paths *before moving*
(:class:`~twin.robot.arm_planner.ArmPlanner`), so that an unreachable target is an
:class:`~twin.kinematics.errors.UnreachablePoseError` with the robot still at rest. A slide that
no arm configuration can follow along the board is carried as a hop (reported). It then executes
the chains in physics (:class:`~twin.robot.runner.MotionRunner`), returns to the start pose and
verifies the outcome from the simulator's truth (:mod:`twin.robot.verify`). Every target comes
from the robot's belief (:class:`~twin.robot.world_model.WorldModel`: the board it localized,
where it believes the pieces stand); the truth only runs the physics and scores. A failed grasp
or a physics blow-up stops the move and is reported in :class:`MoveReport`, never passed.
"""

from __future__ import annotations

import time as wallclock
from collections.abc import Callable
from dataclasses import dataclass, field

import chess
import numpy as np

from twin import config
from twin.board_geometry import square_centre_world

from twin.core import grasp_geometry, movecode
from twin.core.hop import require_legal
from twin.core.plan import plan_move
from twin.robot.arm_planner import PlannedChain, PlannedLine
from twin.robot.blending import junction
from twin.robot.collision_check import Collision
from twin.kinematics.errors import UnreachablePoseError
from twin.robot.errors import GraspFailedError, PhysicsBlowUpError
from twin.robot.grasp_check import GraspOutcome
from twin.robot.position_check import require_reachable
from twin.robot.registry import PieceRegistry
from twin.robot.runner import MotionRunner
from twin.robot.trajectory import joint_move
from twin.robot.verify import Verification, piece_positions, verify_position
from twin.robot.waypoints import Grip, step_chain
from twin.robot.world_model import WorldModel


@dataclass
class StepReport:
    """One executed step.

    Attributes:
        step: The step, e.g. ``slide P e2->e4``.
        executed_as: How it was carried out (``slide``, ``hop``, ``remove``, ``place_reserve``).
        piece: Placement name of the piece handled.
        duration: Simulated time (s), transit to its start included.
        grasp: The grasp's outcome.
        reconfigurations: Mid-air arm reconfigurations the step needed.
    """

    step: str
    executed_as: str
    piece: str
    duration: float = 0.0
    grasp: GraspOutcome | None = None
    reconfigurations: int = 0

    def to_dict(self) -> dict:
        """Return a JSON-ready dict."""
        return {"step": self.step, "executed_as": self.executed_as, "piece": self.piece,
                "duration_s": round(self.duration, 3),
                "grasp": self.grasp.to_dict() if self.grasp else None,
                "reconfigurations": self.reconfigurations}


@dataclass
class MoveReport:
    """The outcome of one move.

    Attributes:
        fen: The position before the move.
        fen_after: The position after it, once the simulator's truth confirms it (None when
            the move failed: the board is then not known to be in it).
        belief: What the motion was planned from (``truth`` or ``localized``).
        uci: The move.
        code: Its robot move code (UCI + hop, capture, castling, en passant, promotion flags).
        kind: The move's kind for statistics (``slide``, ``hop``, ``capture``, ``castling``,
            ``en_passant``, ``promotion``).
        success: Whether the move was carried out and the position verified.
        duration: Simulated time from the start pose back to it (s).
        speed: The speed scale it ran at.
        steps: The executed steps.
        error: What stopped the move (empty if nothing did).
        verification: The check of the position afterwards (None if the move stopped early).
        collisions: Collisions found by the kinematic check of its trajectories.
        planning_wall: Wall time of the planning (s).
        simulation_wall: Wall time of the simulation (s).
    """

    fen: str
    uci: str
    code: str
    kind: str
    success: bool = False
    duration: float = 0.0
    speed: float = 1.0
    steps: list[StepReport] = field(default_factory=list)
    error: str = ""
    verification: Verification | None = None
    collisions: list[Collision] = field(default_factory=list)
    planning_wall: float = 0.0
    simulation_wall: float = 0.0
    fen_after: str | None = None
    belief: str = "truth"

    @property
    def grasps_ok(self) -> bool:
        """Whether every grasp of the move succeeded."""
        return all(s.grasp is not None and s.grasp.success for s in self.steps)

    @property
    def real_time_factor(self) -> float:
        """Simulated seconds per wall second of the simulation."""
        return self.duration / self.simulation_wall if self.simulation_wall > 0 else 0.0

    def to_dict(self) -> dict:
        """Return a JSON-ready dict."""
        return {
            "fen": self.fen, "fen_after": self.fen_after, "uci": self.uci, "code": self.code,
            "kind": self.kind, "belief": self.belief,
            "success": self.success, "duration_s": round(self.duration, 3), "speed": self.speed,
            "error": self.error,
            "grasps_ok": self.grasps_ok,
            "steps": [s.to_dict() for s in self.steps],
            "verification": self.verification.to_dict() if self.verification else None,
            "collisions": [c.to_dict() for c in self.collisions],
            "planning_wall_s": round(self.planning_wall, 3),
            "simulation_wall_s": round(self.simulation_wall, 3),
        }


def move_kind(board: chess.Board, move: chess.Move, code: movecode.MoveCode) -> str:
    """Return the statistics kind of a legal move (the most specific flag)."""
    if code.promotion:
        return "promotion"
    if code.en_passant:
        return "en_passant"
    if code.castling:
        return "castling"
    if code.capture:
        return "capture"
    return "hop" if code.hop else "slide"


def parse_move(board: chess.Board, move: chess.Move | str) -> chess.Move:
    """Return a move given as a python-chess move or UCI text (legality not checked).

    Raises:
        twin.errors.MoveCodeError: If the text is not a UCI move.
    """
    if isinstance(move, chess.Move):
        return move
    return movecode.encode_uci(board, move).move


def collision_penalty(runner: MotionRunner, piece: str, piece_type: chess.PieceType,
                      before: PlannedChain | np.ndarray, overrides: dict[str, np.ndarray | None],
                      q_after: np.ndarray | None = None,
                      piece_final: np.ndarray | None = None) -> Callable[[PlannedChain], float]:
    """Return a function scoring a planned chain's collisions (total depth in m; 0: none).

    It checks, kinematically, the transit from ``before`` (the move's previous chain, or the
    arm's configuration at rest) to the chain's start, as the runner will blend it
    (:func:`twin.robot.blending.junction`), every line and reconfiguration, and (for the move's
    last chain) the transit on to ``q_after``, with the
    fingers open or closed on the piece (which then hangs below the TCP) and the pieces where
    the move's earlier steps leave them (``overrides``; the chain's own piece at
    ``piece_final``, None for the capture box, for the transit after it).
    """
    open_q = config.GRIPPER_OPEN_WIDTH / 2
    closed_q = grasp_geometry.expected_opening(piece_type)
    offset = np.array([0.0, 0.0, -grasp_geometry.grasp_height(piece_type)])
    dt = runner.executor.dt
    checker = runner.checker

    def penalty(planned: PlannedChain) -> float:
        transit = junction(before, planned, runner.limits, dt, runner.bounds).transit
        found = checker.check("transit", transit.q, open_q, ignore_pieces=(piece,), stride=4,
                              overrides=overrides)
        holding = False
        for item in planned.items:
            if isinstance(item, Grip):
                holding = item.action == "close"
                continue
            if isinstance(item, PlannedLine):
                path = item.path.q
            else:
                path = joint_move(item.q_from, item.q_to, runner.limits, dt).q[::5]
            found += checker.check(
                item.line.label if isinstance(item, PlannedLine) else "reconfigure", path,
                closed_q if holding else open_q, held_piece=piece if holding else None,
                held_offset=offset if holding else None, ignore_pieces=(piece,),
                overrides=overrides, stride=2)
        if q_after is not None:
            leave = junction(planned, q_after, runner.limits, dt, runner.bounds).transit
            found += checker.check("home", leave.q, open_q, stride=4,
                                   overrides={**overrides, piece: piece_final})
        return sum(c.depth for c in found)

    return penalty


def _plan_step(runner: MotionRunner, step, name: str, pose, source_xy, chain, q, penalty,
               offset) -> tuple[PlannedChain, object]:
    """Plan a step's chain; a slide no arm configuration can follow is tried as a hop."""
    try:
        return runner.planner.plan(chain, q, penalty), chain
    except UnreachablePoseError:
        if step.kind != "slide":
            raise
        hop = step_chain(step, name, pose, source_xy=source_xy, as_hop=True, offset=offset)
        return runner.planner.plan(hop, q, penalty), hop


def plan_chains(runner: MotionRunner, board: chess.Board, move: chess.Move,
                registry: PieceRegistry, world: WorldModel) -> list[tuple[PlannedChain, str]]:
    """Plan every step of a legal move from the robot's belief, from the arm's configuration.

    Every target comes from ``world`` (the board pose the robot believes, where it believes each
    piece stands, its compensation); the runner's :attr:`~MotionRunner.arm_error` (the
    simulated arm's own positioning error, zero by default) is added as the real arm would add
    it. Each step's plan is chosen among the planner's candidates by its collisions with the
    pieces as the earlier steps leave them (:func:`collision_penalty`). A step that no plan
    reaches is planned again with relaxed lines (samples within
    :data:`twin.robot.cartesian.RELAXED_POSITION_TOLERANCE` of the line where the strict IK
    stalls).

    Returns:
        (planned chain, how it is carried out) per step.

    Raises:
        UnreachablePoseError: If a step cannot be planned.
    """
    pose = world.board_pose
    offset = world.commanded_offset() + runner.arm_error
    runner.planner.set_board_yaw(pose.yaw)
    book = registry.copy()
    planned: list[tuple[PlannedChain, str]] = []
    q = runner.executor.arm_q()
    before: PlannedChain | np.ndarray = q
    overrides: dict[str, np.ndarray | None] = {}
    steps = plan_move(board, move)
    for index, step in enumerate(steps):
        name = book.name_for(step)
        source_xy = world.piece_at(name, step.source)
        chain = step_chain(step, name, pose, source_xy=source_xy,
                           captured_index=len(book.captured), offset=offset)
        final = None if step.target is None else square_centre_world(step.target, pose)
        last = index == len(steps) - 1
        penalty = collision_penalty(runner, name, step.piece.piece_type, before, dict(overrides),
                                    q_after=runner.home if last else None, piece_final=final)
        try:
            result, chain = _plan_step(runner, step, name, pose, source_xy, chain, q, penalty,
                                       offset)
        except UnreachablePoseError:
            # No strict plan: lines whose IK stalls within millimetres of them may do.
            runner.planner.relaxed_lines = True
            try:
                result, chain = _plan_step(runner, step, name, pose, source_xy, chain, q,
                                           penalty, offset)
            finally:
                runner.planner.relaxed_lines = False
        planned.append((result, chain.kind))
        book.apply(step, name)
        overrides[name] = final
        q = result.q_end
        before = result
    return planned


def execute_move(runner: MotionRunner, board: chess.Board, move: chess.Move | str,
                 registry: PieceRegistry | None = None,
                 world: WorldModel | None = None,
                 before: dict[str, np.ndarray] | None = None) -> MoveReport:
    """Carry out a move in physics and verify it (see the module docstring).

    Args:
        runner: The robot; its arm should be at its start pose.
        board: The position before the move (left unchanged).
        move: The move (python-chess or UCI).
        registry: Which body stands where (default: the scene as built); updated in place.
        world: What the robot believes and plans from (default: the oracle,
            :meth:`WorldModel.oracle`, the board where the scene was built).
        before: The pieces' positions the verification measures displacements from (default:
            where they stand now; a move tried again after a failed grasp passes those of its
            first attempt, so that a piece the failed grasp pushed still counts).

    Returns:
        The report; ``success`` is False after a failed grasp, a blow-up or a failed check.

    Raises:
        twin.robot.errors.UnreachablePositionError: If no game reaches the position
            (:func:`twin.robot.position_check.require_reachable`; nothing has moved).
        twin.errors.IllegalMoveError: If the move is not legal in the position.
        twin.errors.MoveCodeError: If ``move`` is not UCI text.
        UnreachablePoseError: If a target cannot be reached (nothing has moved).
    """
    require_reachable(board)
    move = parse_move(board, move)
    require_legal(board, move)
    code = movecode.encode(board, move)
    registry = registry if registry is not None else PieceRegistry.from_scene(runner.scene)
    report = MoveReport(board.fen(), move.uci(), str(code), move_kind(board, move, code),
                        speed=runner.speed)
    wall = wallclock.perf_counter()
    world = world if world is not None else WorldModel.oracle(runner.scene)
    report.belief = world.source
    planned = plan_chains(runner, board, move, registry, world)
    report.planning_wall = wallclock.perf_counter() - wall
    before = before if before is not None else piece_positions(runner.scene)
    handled: set[str] = set()
    start = runner.time
    wall = wallclock.perf_counter()
    try:
        for index, (chain, executed_as) in enumerate(planned):
            then = planned[index + 1][0] if index + 1 < len(planned) else runner.home
            step_report = StepReport(str(chain.chain.step), executed_as, chain.chain.piece_name,
                                     reconfigurations=chain.reconfigurations)
            report.steps.append(step_report)
            handled.add(chain.chain.piece_name)
            try:
                result = runner.run_chain(chain, then)
            except GraspFailedError as exc:
                step_report.grasp = exc.outcome
                raise
            step_report.duration = result.duration
            step_report.grasp = result.grasp
            report.collisions += result.collisions
            registry.apply(chain.chain.step, chain.chain.piece_name)
        runner.go_home(report.collisions)
    except GraspFailedError as exc:
        report.error = str(exc)
        try:
            runner.release_and_retreat()
        except PhysicsBlowUpError as blow_up:
            report.error += f"; then {blow_up}"
    except PhysicsBlowUpError as exc:
        report.error = f"physics blow-up: {exc}"
    report.duration = runner.time - start
    report.simulation_wall = wallclock.perf_counter() - wall
    if report.error:
        return report
    verify_move(runner, report, board, move, registry, before, handled)
    return report


def verify_move(runner: MotionRunner, report: MoveReport, board: chess.Board, move: chess.Move,
                registry: PieceRegistry, before: dict[str, np.ndarray],
                handled: set[str]) -> None:
    """Check the board after a move from the truth and write the outcome into ``report``:
    its verification, success, error (the problems; empty on success) and position after."""
    after = board.copy(stack=False)
    after.push(move)
    report.verification = verify_position(runner.scene, registry, after, before, handled)
    report.success = report.verification.success
    report.error = "; ".join(report.verification.problems)
    if report.success:
        report.fen_after = after.fen()


def summary(report: MoveReport) -> str:
    """Return a one-line summary of a move report."""
    status = "ok" if report.success else "FAILED"
    grasp = "grasps ok" if report.grasps_ok else "grasp failed"
    displaced = report.verification.max_displacement_mm if report.verification else float("nan")
    text = (f"{report.code} ({report.kind}) {status} in {report.duration:.2f} s sim at speed "
            f"{report.speed:g}; {grasp}; largest displacement of another piece "
            f"{displaced:.1f} mm; {len(report.collisions)} planned-path collisions")
    if report.error:
        text += f": {report.error}"
    return text
