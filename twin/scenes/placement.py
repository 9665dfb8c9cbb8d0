"""Where each piece stands: from a FEN to world poses, with optional in-square offsets and yaw.

Pure functions (python-chess and numpy only), so that the scene, the data labels and the tests
share one answer to "where was this piece put".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import chess
import numpy as np

from twin import board_geometry, config
from twin.errors import InvalidFenError

#: Spare pieces kept beside the board for promotions, per colour.
RESERVE_TYPES = (chess.QUEEN, chess.QUEEN, chess.ROOK, chess.BISHOP, chess.KNIGHT)
#: Spacing of the reserve rows and columns (m).
RESERVE_SPACING = 0.055


@dataclass(frozen=True)
class Placement:
    """One piece put in the scene.

    Attributes:
        name: Unique name, e.g. ``"Pe2"`` (FEN symbol and start square) or ``"reserve_Q0"``.
        piece: The python-chess piece.
        square: The square it stands on, or None for a reserve piece.
        xy: World (x, y) of its axis in metres.
        yaw: Rotation about the vertical axis in radians (0: the knight's head faces +y).
        offset: In-square offset (dx, dy) in the board frame, metres (zero for reserve pieces).
    """

    name: str
    piece: chess.Piece
    square: chess.Square | None
    xy: tuple[float, float]
    yaw: float
    offset: tuple[float, float] = (0.0, 0.0)


def parse_fen(fen: str) -> chess.Board:
    """Parse a FEN (or ``"startpos"``) into a board.

    Raises:
        InvalidFenError: If python-chess rejects the FEN, naming the FEN and the reason.
    """
    if fen.strip() == "startpos":
        return chess.Board()
    try:
        board = chess.Board(fen)
    except ValueError as exc:
        raise InvalidFenError(f"invalid FEN {fen!r}: {exc}") from None
    return board


def facing_yaw(piece: chess.Piece, board_yaw: float) -> float:
    """Return the yaw at which a piece faces the opponent (White faces +y, Black -y)."""
    return board_yaw + (0.0 if piece.color == chess.WHITE else math.pi)


def place_pieces(
    board: chess.Board,
    pose: config.BoardPose = config.BoardPose(),
    *,
    offsets: dict[chess.Square, tuple[float, float]] | None = None,
    yaws: dict[chess.Square, float] | None = None,
    rng: np.random.Generator | None = None,
    max_offset: float = 0.0,
    max_yaw: float = 0.0,
    scale: float = 1.0,
) -> list[Placement]:
    """Place the pieces of a position on the board.

    Explicit ``offsets`` and ``yaws`` win; otherwise, with ``rng`` given, each piece gets a
    uniform random offset within ``max_offset`` (per axis) and a yaw within ``max_yaw`` of its
    facing direction.

    Args:
        board: The position.
        pose: The board's pose in the world.
        offsets: Per square (dx, dy) offsets from the square centre, board frame, metres.
        yaws: Per square extra yaw in radians (added to the facing direction).
        rng: Random generator for jitter.
        max_offset: Largest random offset per axis (m).
        max_yaw: Largest random extra yaw (rad).
        scale: The board's size as a share of the robot's (its square centres scaled about
            the board's centre; the offsets are taken as given).
    """
    offsets = offsets or {}
    yaws = yaws or {}
    placements = []
    for square, piece in sorted(board.piece_map().items()):
        if square in offsets:
            dx, dy = offsets[square]
        elif rng is not None and max_offset > 0:
            dx, dy = rng.uniform(-max_offset, max_offset, size=2)
        else:
            dx, dy = 0.0, 0.0
        if square in yaws:
            extra = yaws[square]
        elif rng is not None and max_yaw > 0:
            extra = float(rng.uniform(-max_yaw, max_yaw))
        else:
            extra = 0.0
        xy_board = board_geometry.square_centre_board(square) * scale + [dx, dy]
        xy = board_geometry.board_to_world(xy_board, pose)[:2]
        placements.append(
            Placement(
                name=f"{piece.symbol()}{chess.square_name(square)}",
                piece=piece,
                square=square,
                xy=(float(xy[0]), float(xy[1])),
                yaw=facing_yaw(piece, pose.yaw) + extra,
                offset=(float(dx), float(dy)),
            )
        )
    return placements


def reserve_placements() -> list[Placement]:
    """Place the spare pieces for promotions in two rows beside the board (White nearer)."""
    cx, cy = config.RESERVE_CENTRE
    placements = []
    for row, color in enumerate((chess.WHITE, chess.BLACK)):
        for i, piece_type in enumerate(RESERVE_TYPES):
            piece = chess.Piece(piece_type, color)
            x = cx + (row - 0.5) * RESERVE_SPACING
            y = cy + (i - (len(RESERVE_TYPES) - 1) / 2) * RESERVE_SPACING
            placements.append(
                Placement(
                    name=f"reserve_{piece.symbol()}{i}",
                    piece=piece,
                    square=None,
                    xy=(x, y),
                    yaw=facing_yaw(piece, 0.0),
                )
            )
    return placements
