"""The simulated human: who chooses the opponent's moves, and how a person's hand sets them down.

A person's hand is not simulated: the human's move changes the physics state directly, by
setting the pieces' free joints, and the physics then settles a moment
(:data:`~twin.config.HUMAN_SETTLE_S`). The robot learns of the move only by looking
(:mod:`twin.game.perceive`). The move is carried out as the robot's own plan of it
(:func:`twin.core.plan.plan_move`) so that captures, castling, en passant and promotion change
the same bodies the robot would: a captured piece is set aside in the capture box (where the
robot drops its own captures, at the next free drop spot), a promoting pawn is set aside too
and a reserve piece of the promoted type takes its place.

A person is not exact (:class:`Imprecision`, twin defaults in :mod:`twin.config`): every piece
set down lands off its square's centre by a Gaussian offset per axis (cut at a maximum) and
turned by a Gaussian yaw about the direction it faces; now and then a neighbour of the target
square is brushed and pushed a little, never off its square.

The moves come from a :class:`MoveSource`: a second engine at a set strength
(:class:`EngineMoves`, Stockfish's ``UCI_Elo``) or a PGN game replayed (:class:`ReplayMoves`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import chess
import mujoco
import numpy as np

from twin import config
from twin.board_geometry import board_to_world, square_centre_board, world_to_board
from twin.core.plan import plan_move
from twin.game.errors import GameError
from twin.robot.registry import PieceRegistry
from twin.robot.waypoints import box_drop_xy
from twin.scenes.builder import CAPTURE_BOX_WALL, TwinScene, set_piece_pose
from twin.scenes.placement import facing_yaw


@dataclass(frozen=True)
class Imprecision:
    """How far from exact a person sets pieces down (metres, degrees, a probability)."""

    offset_sigma: float = config.HUMAN_OFFSET_SIGMA
    offset_max: float = config.HUMAN_OFFSET_MAX
    yaw_sigma_deg: float = config.HUMAN_YAW_SIGMA_DEG
    nudge_probability: float = config.HUMAN_NUDGE_PROBABILITY
    nudge_max: float = config.HUMAN_NUDGE_MAX

    @classmethod
    def exact(cls) -> "Imprecision":
        """A perfectly precise hand (every piece on its centre, facing straight, no nudge)."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0)

    def offset(self, rng: np.random.Generator) -> np.ndarray:
        """Draw an in-square offset (board frame, m)."""
        if self.offset_sigma <= 0:
            return np.zeros(2)
        return np.clip(rng.normal(0.0, self.offset_sigma, 2), -self.offset_max, self.offset_max)

    def yaw(self, rng: np.random.Generator) -> float:
        """Draw an extra yaw (rad)."""
        return math.radians(float(rng.normal(0.0, self.yaw_sigma_deg))) if self.yaw_sigma_deg else 0.0


class MoveSource(Protocol):
    """Chooses the human's move in a position."""

    def next_move(self, board: chess.Board) -> chess.Move: ...


class EngineMoves:
    """Moves from an engine at a set strength (``elo``: Stockfish's UCI_Elo; None: full strength).

    The engine is opened by the caller (a :class:`twin.game.engine.Engine`) and closed by it.
    """

    def __init__(self, engine, depth: int | None = None, time_s: float | None = 0.05) -> None:
        self.engine = engine
        self.depth = depth
        self.time_s = None if depth is not None else time_s

    def next_move(self, board: chess.Board) -> chess.Move:
        move, _ = self.engine.best_move(board, depth=self.depth, time_s=self.time_s)
        return move


class ReplayMoves:
    """The moves of one side of a recorded game, played where the game stands.

    At each of the human's turns the game's move at the same ply is played if it is legal on
    the board; once the robot's own moves have made it illegal, the ``fallback`` source plays
    (a :class:`GameError` without one). :attr:`left_at` is the first ply the replay could not
    follow.
    """

    def __init__(self, game: "chess.pgn.Game", fallback: MoveSource | None = None) -> None:
        self.start = game.board()
        self.moves = list(game.mainline_moves())
        self.fallback = fallback
        self.left_at: int | None = None

    def next_move(self, board: chess.Board) -> chess.Move:
        ply = len(board.move_stack)
        move = self.moves[ply] if ply < len(self.moves) else None
        if move is not None and move in board.legal_moves and self.left_at is None:
            return move
        if self.left_at is None:
            self.left_at = ply
        if self.fallback is None:
            why = "the game has ended" if move is None else f"its move {move.uci()} is illegal here"
            raise GameError(f"--replay: the replayed game cannot go on at ply {ply + 1} ({why}); "
                            "give --human-elo's engine to go on from there")
        return self.fallback.next_move(board)


@dataclass
class HumanMove:
    """What the human did on the board (the truth; the robot must see it for itself).

    Attributes:
        move: The move.
        san: Its standard algebraic notation.
        placed_mm: Placement name -> (dx, dy) offset from its square's centre (board frame, mm)
            of every piece set down on the board.
        nudged: Placement name -> (dx, dy) push (mm) of a neighbour brushed, if any.
        set_aside: Placement names of the pieces put in the capture box.
        settle_s: Simulated seconds the physics settled afterwards.
    """

    move: chess.Move
    san: str
    placed_mm: dict[str, tuple[float, float]] = field(default_factory=dict)
    nudged: dict[str, tuple[float, float]] = field(default_factory=dict)
    set_aside: list[str] = field(default_factory=list)
    settle_s: float = 0.0

    def to_dict(self) -> dict:
        """Return a JSON-ready dict."""
        return {"uci": self.move.uci(), "san": self.san,
                "placed_mm": {k: [round(v, 2) for v in xy] for k, xy in self.placed_mm.items()},
                "nudged_mm": {k: [round(v, 2) for v in xy] for k, xy in self.nudged.items()},
                "set_aside": self.set_aside}


def _on_board(scene: TwinScene, square: chess.Square, offset: np.ndarray) -> np.ndarray:
    pose = scene.config.board_pose
    return board_to_world(square_centre_board(square) + offset, pose)


def _nudge(scene: TwinScene, registry: PieceRegistry, move: chess.Move, moved: set[str],
           imprecision: Imprecision, rng: np.random.Generator) -> dict[str, tuple[float, float]]:
    """Maybe push a neighbour of the target square a little, keeping it on its square."""
    if imprecision.nudge_probability <= 0 or rng.random() >= imprecision.nudge_probability:
        return {}
    near = [sq for sq in chess.SquareSet(chess.BB_KING_ATTACKS[move.to_square])
            if sq in registry.on_board and registry.on_board[sq] not in moved]
    if not near:
        return {}
    square = near[int(rng.integers(len(near)))]
    name = registry.on_board[square]
    pose = scene.config.board_pose
    pos, rot = scene.piece_pose(name)
    angle = rng.uniform(0.0, 2 * math.pi)
    push = rng.uniform(0.0, imprecision.nudge_max) * np.array([math.cos(angle), math.sin(angle)])
    now = world_to_board(pos, pose)[:2] - square_centre_board(square)
    limit = config.SQUARE_SIZE / 2 - 0.012  # the piece's base stays inside its square
    new = np.clip(now + push, -limit, limit)
    yaw = math.atan2(rot[1, 0], rot[0, 0])
    set_piece_pose(scene.data, name, _on_board(scene, square, new), yaw)
    return {name: tuple(float(v) * 1e3 for v in new - now)}


def apply_move(scene: TwinScene, executor, registry: PieceRegistry, board: chess.Board,
               move: chess.Move, rng: np.random.Generator,
               imprecision: Imprecision = Imprecision()) -> HumanMove:
    """Carry out a legal move by hand: set the pieces' free joints, then let physics settle.

    Updates ``registry`` (which body stands where) as the move's steps do; ``board`` is left
    unchanged. ``executor`` (a :class:`twin.robot.executor.Executor`) holds the arm still while
    the pieces settle.
    """
    done = HumanMove(move, board.san(move))
    moved: set[str] = set()
    pose = scene.config.board_pose
    for step in plan_move(board, move):
        name = registry.name_for(step)
        moved.add(name)
        if step.target is None:
            xy = box_drop_xy(len(registry.captured))
            set_piece_pose(scene.data, name, (xy[0], xy[1], CAPTURE_BOX_WALL),
                           facing_yaw(step.piece, 0.0))
            done.set_aside.append(name)
        else:
            offset = imprecision.offset(rng)
            set_piece_pose(scene.data, name, _on_board(scene, step.target, offset),
                      facing_yaw(step.piece, pose.yaw) + imprecision.yaw(rng))
            done.placed_mm[name] = (float(offset[0]) * 1e3, float(offset[1]) * 1e3)
        registry.apply(step, name)
    done.nudged = _nudge(scene, registry, move, moved, imprecision, rng)
    mujoco.mj_forward(scene.model, scene.data)
    start = executor.time
    executor.hold(config.HUMAN_SETTLE_S)
    done.settle_s = executor.time - start
    return done


class SimulatedHuman:
    """The opponent: a move source and a hand (see the module docstring)."""

    def __init__(self, moves: MoveSource, imprecision: Imprecision = Imprecision()) -> None:
        self.moves = moves
        self.imprecision = imprecision

    def play(self, scene: TwinScene, executor, registry: PieceRegistry, board: chess.Board,
             rng: np.random.Generator) -> HumanMove:
        """Choose a move in ``board`` and set it down on the simulated board."""
        move = self.moves.next_move(board)
        if move not in board.legal_moves:
            raise GameError(f"the human's move source gave {move.uci()}, illegal in {board.fen()}")
        return apply_move(scene, executor, registry, board, move, rng, self.imprecision)
