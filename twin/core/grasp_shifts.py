"""Where the grasp benchmark puts a piece: shifts off the square centre, their directions, targets.

Pure geometry (no MuJoCo), in the board frame (+x towards the h-file, +y towards rank 8).

The paper's grasp experiment (SPEC, Table 3) shifts a piece from its square's centre "halfway"
and to the "edge" in four directions. Its *edge* is defined by the piece: the base tangent to the
square's edge, a shift of ``SQUARE_SIZE / 2 - base radius`` (15 mm for the pawn, 5 mm for the
king). The paper also describes its intermediate shift as 6.25 mm (1/8 square) from the edge;
that cannot hold for the king, whose base is 40 mm wide (its edge shift is 5 mm, less than
6.25 mm). The twin therefore defines **halfway** as the midpoint between the centre and the edge
(7.5 mm for the pawn, 2.5 mm for the king), and also takes any shift in millimetres.

Directions are the paper's: *left* (-x), *right* (+x), *up* (+y, away from the robot base) and
*down* (-y), in the board frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import chess
import numpy as np

from twin import config
from twin.board_geometry import square_centre_board
from twin.errors import TwinError

#: Direction name -> unit vector in the board frame (SPEC: "up" is +y, away from the base).
DIRECTIONS: dict[str, tuple[float, float]] = {
    "left": (-1.0, 0.0), "right": (1.0, 0.0), "up": (0.0, 1.0), "down": (0.0, -1.0),
}
#: The named shifts, in the paper's order.
NAMED_SHIFTS = ("centre", "halfway", "edge")
#: Piece names the options take (python-chess's names).
PIECE_NAMES = {chess.piece_name(pt): pt for pt in chess.PIECE_TYPES}


class ShiftError(TwinError):
    """A shift, direction, piece or square the benchmark cannot use."""


def base_radius(piece_type: chess.PieceType) -> float:
    """Return the radius of a piece's base (SPEC widths), m."""
    return config.PIECE_DIMENSIONS[piece_type][1] / 2


def edge_shift(piece_type: chess.PieceType) -> float:
    """Return the shift (m) that puts the piece's base tangent to its square's edge."""
    return config.SQUARE_SIZE / 2 - base_radius(piece_type)


def shift_distance(shift: str | float, piece_type: chess.PieceType) -> float:
    """Return a shift's length (m): ``centre`` 0, ``halfway``, ``edge``, or a number of mm.

    Raises:
        ShiftError: For an unknown name or a negative number.
    """
    if shift == "centre":
        return 0.0
    if shift == "halfway":
        return edge_shift(piece_type) / 2
    if shift == "edge":
        return edge_shift(piece_type)
    if isinstance(shift, str):
        raise ShiftError(f"unknown shift {shift!r}: use centre, halfway, edge or a number of mm")
    if not shift >= 0:  # also refuses NaN
        raise ShiftError(f"a shift must be a distance >= 0 mm, got {shift:g}")
    return float(shift) * 1e-3


def shift_vector(shift: str | float, direction: str, piece_type: chess.PieceType) -> np.ndarray:
    """Return a shift as a board-frame (dx, dy) offset in metres (zero for ``centre``)."""
    if direction not in DIRECTIONS:
        raise ShiftError(f"unknown direction {direction!r}: choose from {', '.join(DIRECTIONS)}")
    return shift_distance(shift, piece_type) * np.asarray(DIRECTIONS[direction])


def check_on_board(square: chess.Square, offset: np.ndarray, piece_type: chess.PieceType) -> None:
    """Raise unless the piece's base, shifted by ``offset`` from the square centre, is on the board.

    Raises:
        ShiftError: If any part of the base would lie beyond the board's outer edge.
    """
    centre = square_centre_board(square) + np.asarray(offset, dtype=float)
    reach = np.abs(centre) + base_radius(piece_type)
    if np.any(reach > config.BOARD_SIZE / 2 + 1e-9):
        raise ShiftError(
            f"shifting the {chess.piece_name(piece_type)} on {chess.square_name(square)} by "
            f"{np.round(np.asarray(offset) * 1e3, 1).tolist()} mm puts it off the board")


def target_square(square: chess.Square) -> chess.Square:
    """Return where the benchmark carries a piece: the diagonal neighbour towards the centre."""
    file, rank = chess.square_file(square), chess.square_rank(square)
    return chess.square(file + (1 if file < 4 else -1), rank + (1 if rank < 4 else -1))


@dataclass(frozen=True)
class Condition:
    """One cell of the benchmark: a piece on a square, shifted, in a direction.

    Attributes:
        piece: Piece name (``pawn``, ``king``...).
        square: Square name.
        shift: ``centre``, ``halfway``, ``edge`` or a number of mm.
        direction: A :data:`DIRECTIONS` name (``-`` for the centre).
    """

    piece: str
    square: str
    shift: str | float
    direction: str

    @property
    def piece_type(self) -> chess.PieceType:
        return PIECE_NAMES[self.piece]

    @property
    def chess_square(self) -> chess.Square:
        return chess.parse_square(self.square)

    def offset(self) -> np.ndarray:
        """Return the board-frame shift of the piece (m)."""
        if self.direction == "-":
            return np.zeros(2)
        return shift_vector(self.shift, self.direction, self.piece_type)

    @property
    def key(self) -> str:
        """A stable name, e.g. ``pawn_a1_edge_up`` or ``king_h8_7.5mm_left``."""
        shift = self.shift if isinstance(self.shift, str) else f"{self.shift:g}mm"
        return f"{self.piece}_{self.square}_{shift}" + (
            "" if self.direction == "-" else f"_{self.direction}")

    def to_dict(self) -> dict:
        return {"piece": self.piece, "square": self.square, "shift": self.shift,
                "direction": self.direction, "shift_mm": round(float(
                    np.linalg.norm(self.offset())) * 1e3, 3)}


def conditions(pieces, squares, shifts, directions) -> list[Condition]:
    """Return the benchmark's conditions: every piece x square x shift x direction.

    A zero shift (``centre`` or 0 mm) is one condition per piece and square, not one per
    direction. Every shifted piece is checked to stay on the board.

    Raises:
        ShiftError: For an unknown piece, square, shift or direction, or a piece off the board.
    """
    out: list[Condition] = []
    for piece in pieces:
        if piece not in PIECE_NAMES:
            raise ShiftError(f"unknown piece {piece!r}: choose from {', '.join(PIECE_NAMES)}")
        for square in squares:
            if square not in chess.SQUARE_NAMES:
                raise ShiftError(f"unknown square {square!r}: use a1 ... h8")
            for shift in shifts:
                if shift_distance(shift, PIECE_NAMES[piece]) == 0.0:
                    out.append(Condition(piece, square, shift, "-"))
                    continue
                for direction in directions:
                    cond = Condition(piece, square, shift, direction)
                    check_on_board(cond.chess_square, cond.offset(), cond.piece_type)
                    out.append(cond)
    return out
