"""Hop or slide: must a moving piece be lifted over the others?

The real robot (SPEC, "Motion") moves a piece in one of two ways: it *slides* it (grasps it,
pushes it along the board on the straight line to its target square and releases it) or it
*hops* it (lifts it above the other pieces, carries it over and sets it down). The real robot's
rule is "a knight hops when a square on its L-path is occupied; pieces otherwise slide". The twin
decides from the geometry of the board for every piece, and keeps the real rule for knights:

* **Sweep.** While it slides, the piece and the fingers around it sweep the straight segment
  from the source square's centre to the target square's centre, dilated by a sweep radius
  ``max(clearance, base radius of the moving piece)``. The default clearance is the footprint
  of the gripper *closed* on the piece, as it is during a slide
  (:func:`twin.core.grasp_geometry.slide_clearance`): seen from above each finger is a
  21 mm (depth, along the closing direction) x 25 mm (width) block whose inner face stands at
  the finger's opening on the piece; the hand's yaw, held during a slide (the fingers close
  along one of the board's diagonals, :mod:`twin.robot.arm_planner`), makes any angle with the
  direction of motion, and the block's far corner, ``hypot(opening + depth, width / 2)``,
  bounds the swept half-width in every direction. The widest grip is the
  knight's (8.3 mm opening, counting its head's box with its half-diagonal): 31.9 mm. (The
  open gripper's half-span, 17.5 + 21 = 38.5 mm, only matters while grasping and releasing, at
  the ends of the path.)
* **Obstacles.** Every other piece is a disk of its base radius (``PIECE_DIMENSIONS``) at its
  square's centre. A piece blocks the slide when its disk meets the sweep at a point strictly
  between the two ends, that is when its centre projects inside the segment at a distance below
  ``sweep radius + its base radius``. A piece whose nearest point of the path is the source or
  the target is not in the way: the gripper comes no closer to it while sliding than while
  grasping or releasing, which a hop does too.
* **Knights** also hop when any square of either L-path (two squares along the long leg then one
  across, or one across then two along) is occupied: the real robot's rule, OR-ed with the sweep.

At the level of a chess move (:func:`path_obstacles`, :func:`needs_hop`) the board is taken as the
robot finds it when it slides (the order of :mod:`twin.core.plan`): a captured piece (the one on
the target square, or the passed pawn of an en passant capture) has already been removed; when
castling, the king moves first, so the rook passes over the king's new square and always hops; a
promotion slides nothing (the pawn is taken off the board and a reserve piece set down from above).
Standard chess only (no Chess960 castling).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterator, Mapping

import chess

from twin import config
from twin.board_geometry import square_centre_board
from twin.errors import IllegalMoveError
from twin.core.grasp_geometry import slide_clearance

DEFAULT_CLEARANCE = slide_clearance()
"""Default sweep radius in metres (0.0319): the closed gripper's footprint radius on the widest grip."""

_CENTRES: tuple[tuple[float, float], ...] = tuple(
    (float(c[0]), float(c[1])) for c in (square_centre_board(sq) for sq in chess.SQUARES)
)
_MAX_BASE_RADIUS = max(width for _, width in config.PIECE_DIMENSIONS.values()) / 2
_EPS = 1e-9


def base_radius(piece_type: chess.PieceType) -> float:
    """Return the base radius of a piece type in metres (half its base width)."""
    return config.PIECE_DIMENSIONS[piece_type][1] / 2


def require_legal(board: chess.Board, move: chess.Move) -> None:
    """Raise if a move is not legal on a board.

    Raises:
        IllegalMoveError: The move is not legal in the position; the message names the move and
            the FEN.
    """
    if not board.is_legal(move):
        raise IllegalMoveError(f"move {move.uci()} is not legal in the position {board.fen()}")


def captured_square(board: chess.Board, move: chess.Move) -> chess.Square | None:
    """Return the square of the piece a move captures, or None if it captures nothing.

    This is the target square, except for en passant, where it is the passed pawn's square.
    """
    if board.is_en_passant(move):
        return chess.square(chess.square_file(move.to_square), chess.square_rank(move.from_square))
    if board.is_capture(move):
        return move.to_square
    return None


def castling_squares(
    board: chess.Board, move: chess.Move
) -> tuple[tuple[chess.Square, chess.Square], tuple[chess.Square, chess.Square]]:
    """Return ``((king_from, king_to), (rook_from, rook_to))`` of a castling move.

    Args:
        board: The position before the move (standard chess).
        move: A castling move, in standard (e1g1) or king-takes-rook (e1h1) notation.
    """
    rank = chess.square_rank(move.from_square)
    kingside = board.is_kingside_castling(move)
    king_to = chess.square(6 if kingside else 2, rank)
    rook_to = chess.square(5 if kingside else 3, rank)
    on_target = board.piece_at(move.to_square)
    if on_target == chess.Piece(chess.ROOK, board.turn):
        rook_from = move.to_square
    else:
        rook_from = chess.square(7 if kingside else 0, rank)
    return (move.from_square, king_to), (rook_from, rook_to)


def knight_path_squares(source: chess.Square, target: chess.Square) -> list[chess.Square]:
    """Return the squares of both L-paths of a knight's jump, without its ends.

    One path runs two squares along the long leg and then one across, the other one across and
    then two along; for g1-f3 they are g2, g3 and f1, f2. Returns an empty list when the two
    squares are not a knight's jump apart.
    """
    fx, fy = chess.square_file(source), chess.square_rank(source)
    dx, dy = chess.square_file(target) - fx, chess.square_rank(target) - fy
    if sorted((abs(dx), abs(dy))) != [1, 2]:
        return []
    sx, sy = (dx > 0) - (dx < 0), (dy > 0) - (dy < 0)
    if abs(dy) == 2:  # long leg along the file
        cells = [(fx, fy + sy), (fx, fy + 2 * sy), (fx + sx, fy), (fx + sx, fy + sy)]
    else:  # long leg along the rank
        cells = [(fx + sx, fy), (fx + 2 * sx, fy), (fx, fy + sy), (fx + sx, fy + sy)]
    return [chess.square(f, r) for f, r in cells]


@functools.lru_cache(maxsize=None)
def _near_path(
    source: chess.Square, target: chess.Square, sweep: float
) -> tuple[tuple[chess.Square, float], ...]:
    """Return (square, distance) of every square whose centre could block a slide.

    A square qualifies when its centre projects strictly inside the segment source -> target
    and lies closer to it than ``sweep`` plus the largest base radius.
    """
    ax, ay = _CENTRES[source]
    bx, by = _CENTRES[target]
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    if length2 == 0.0:
        return ()
    length = math.sqrt(length2)
    reach = sweep + _MAX_BASE_RADIUS
    near = []
    for sq in chess.SQUARES:
        if sq in (source, target):
            continue
        px, py = _CENTRES[sq][0] - ax, _CENTRES[sq][1] - ay
        t = (px * dx + py * dy) / length2
        if not _EPS < t < 1.0 - _EPS:
            continue
        distance = abs(px * dy - py * dx) / length
        if distance < reach:
            near.append((sq, distance))
    return tuple(near)


def slide_obstacles(
    occupancy: Mapping[chess.Square, chess.Piece],
    source: chess.Square,
    target: chess.Square,
    *,
    clearance: float = DEFAULT_CLEARANCE,
) -> list[chess.Square]:
    """Return the squares whose pieces block sliding one piece from source to target.

    This is the geometric test of the module docstring (plus the L-path rule for a knight) for a
    single displacement, on the board as it is at that moment; it knows nothing of chess rules.

    Args:
        occupancy: Square -> piece map of the board at the moment of the slide; it must hold the
            moving piece on ``source``. A piece on ``target`` is ignored (a capture is removed
            first).
        source: The square the piece leaves.
        target: The square it goes to.
        clearance: Sweep radius of the gripper around the piece's axis, in metres; the sweep
            radius used is the larger of this and the moving piece's base radius.

    Returns:
        The blocking squares, sorted; empty when the piece can slide.

    Raises:
        ValueError: ``occupancy`` has no piece on ``source``.
    """
    piece = occupancy.get(source)
    if piece is None:
        raise ValueError(f"no piece on {chess.square_name(source)} to slide")
    sweep = max(clearance, base_radius(piece.piece_type))
    blockers = {
        sq
        for sq, distance in _near_path(source, target, sweep)
        if sq in occupancy and distance < sweep + base_radius(occupancy[sq].piece_type) - _EPS
    }
    if piece.piece_type == chess.KNIGHT:
        blockers.update(sq for sq in knight_path_squares(source, target) if sq in occupancy)
    blockers.discard(target)
    return sorted(blockers)


class _BoardOccupancy(Mapping[chess.Square, chess.Piece]):
    """Square -> piece view of a board with some squares changed, read lazily.

    Cheaper than ``board.piece_map()`` for the few look-ups a slide test makes.
    """

    def __init__(self, board: chess.Board) -> None:
        self._board = board
        self._changes: dict[chess.Square, chess.Piece | None] = {}

    def remove(self, square: chess.Square) -> None:
        self._changes[square] = None

    def displace(self, source: chess.Square, target: chess.Square) -> None:
        piece = self[source]
        self._changes[source] = None
        self._changes[target] = piece

    def __getitem__(self, square: chess.Square) -> chess.Piece:
        piece = self._changes[square] if square in self._changes else self._board.piece_at(square)
        if piece is None:
            raise KeyError(square)
        return piece

    def __iter__(self) -> Iterator[chess.Square]:
        return (sq for sq in chess.SQUARES if sq in self)

    def __len__(self) -> int:
        return sum(1 for _ in self)


def path_obstacles(
    board: chess.Board, move: chess.Move, *, clearance: float = DEFAULT_CLEARANCE
) -> list[chess.Square]:
    """Return the squares whose pieces make a legal move hop, for reporting.

    The board is taken as the robot finds it at each slide (see the module docstring): a
    captured piece is removed first; when castling, the king's move and then the rook's move on
    the board after the king's move (the king's new square is then always among the squares
    named); a promotion slides nothing and returns an empty list.

    Args:
        board: The position before the move.
        move: A legal move in that position.
        clearance: Sweep radius in metres (see :func:`slide_obstacles`).

    Returns:
        The blocking squares, sorted and without repeats; empty when every slide is free.

    Raises:
        IllegalMoveError: The move is not legal on the board.
    """
    require_legal(board, move)
    if move.promotion is not None:
        return []
    occupancy = _BoardOccupancy(board)
    if board.is_castling(move):
        (king_from, king_to), (rook_from, rook_to) = castling_squares(board, move)
        blockers = set(slide_obstacles(occupancy, king_from, king_to, clearance=clearance))
        occupancy.displace(king_from, king_to)
        blockers.update(slide_obstacles(occupancy, rook_from, rook_to, clearance=clearance))
        return sorted(blockers)
    captured = captured_square(board, move)
    if captured is not None:
        occupancy.remove(captured)
    return slide_obstacles(occupancy, move.from_square, move.to_square, clearance=clearance)


def needs_hop(
    board: chess.Board, move: chess.Move, *, clearance: float = DEFAULT_CLEARANCE
) -> bool:
    """Return whether a legal move makes the robot hop a piece (the move code's hop flag).

    True when :func:`path_obstacles` names any square: for castling always (the rook hops over the
    king), for a promotion never.

    Args:
        board: The position before the move.
        move: A legal move in that position.
        clearance: Sweep radius in metres (see :func:`slide_obstacles`).

    Raises:
        IllegalMoveError: The move is not legal on the board.
    """
    return bool(path_obstacles(board, move, clearance=clearance))
