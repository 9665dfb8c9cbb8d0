"""The positions of a data set: sampled from PGN games, or from seeded self-play, and split.

Two positions are the same when their piece placement and side to move are (the board part of
the FEN plus ``w``/``b``); each distinct position keeps the full FEN of its first occurrence.
Positions that the piece pool cannot set up (:data:`twin.scenes.builder.POOL_COUNTS`, e.g. a
third queen) are left out before sampling. Splits are by position: the sample is shuffled, then
cut 80/10/10, so no position is in two splits.
"""

from __future__ import annotations

import os
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import chess
import numpy as np

from twin.core.pgn import PgnError, iter_games
from twin.datagen.errors import NotEnoughPositionsError

#: Split names and their shares.
SPLITS = ("train", "val", "test")
SPLIT_SHARES = (0.8, 0.1, 0.1)
#: Value of each piece type for the material-greedy self-play policy.
PIECE_VALUES = {chess.PAWN: 1, chess.KNIGHT: 3, chess.BISHOP: 3, chess.ROOK: 5, chess.QUEEN: 9,
                chess.KING: 0}
#: Self-play: longest game (plies) and the chance of playing the greedy move.
SELF_PLAY_MAX_PLIES = 160
SELF_PLAY_GREEDY = 0.8


@dataclass(frozen=True)
class Position:
    """One position of a data set.

    Attributes:
        fen: Full FEN (of the position's first occurrence).
        split: ``"train"``, ``"val"`` or ``"test"``.
    """

    fen: str
    split: str


def position_key(board: chess.Board) -> str:
    """Return the identity of a position: piece placement and side to move."""
    return f"{board.board_fen()} {'w' if board.turn == chess.WHITE else 'b'}"


def fits_pool(board: chess.Board | str, pool: dict[int, int] | None = None) -> bool:
    """Whether the piece pool holds enough pieces of every type for a position.

    Args:
        board: The position (a board, or a FEN).
        pool: Pieces per type and colour (default :data:`twin.scenes.builder.POOL_COUNTS`).
    """
    if pool is None:
        from twin.scenes.builder import POOL_COUNTS as pool
    placement = board.board_fen() if isinstance(board, chess.Board) else board.split()[0]
    counts = Counter(c for c in placement if c.isalpha())
    return all(n <= pool[chess.Piece.from_symbol(c).piece_type] for c, n in counts.items())


def pgn_positions(path: str | os.PathLike) -> dict[str, str]:
    """Return every distinct position of every game of a PGN file (key -> first full FEN).

    Games that python-chess reports errors for (illegal or unreadable moves) are skipped.

    Raises:
        PgnError: If the file is missing, unreadable, or holds no valid game.
    """
    path = Path(path)
    positions: dict[str, str] = {}
    valid = 0
    for game in iter_games(path):
        if game.errors:
            continue
        board = game.board()
        moves = list(game.mainline_moves())
        if not moves:
            continue
        valid += 1
        positions.setdefault(position_key(board), board.fen())
        for move in moves:
            board.push(move)
            positions.setdefault(position_key(board), board.fen())
    if valid == 0:
        raise PgnError(f"{path} holds no game that python-chess can parse")
    return positions


def _greedy_move(board: chess.Board, rng: np.random.Generator) -> chess.Move:
    moves = list(board.legal_moves)
    if rng.random() >= SELF_PLAY_GREEDY:
        return moves[int(rng.integers(len(moves)))]
    gains = []
    for move in moves:
        captured = board.piece_type_at(move.to_square) if board.is_capture(move) else None
        if captured is None and board.is_en_passant(move):
            captured = chess.PAWN
        gain = PIECE_VALUES[captured] if captured else 0
        if move.promotion:
            gain += PIECE_VALUES[move.promotion] - 1
        gains.append(gain + rng.random() * 0.5)
    return moves[int(np.argmax(gains))]


def self_play_positions(count: int, seed: int) -> dict[str, str]:
    """Return at least ``count`` distinct positions from seeded material-greedy self-play.

    Each game starts from the initial position; at each ply the side to move plays, with
    probability :data:`SELF_PLAY_GREEDY`, the move that wins the most material (captures and
    promotions by piece value, ties broken at random), otherwise a random legal move. A game
    ends at mate, stalemate, insufficient material or :data:`SELF_PLAY_MAX_PLIES`; games are
    played until there are ``count`` distinct positions.
    """
    rng = np.random.default_rng([seed, 0x5E1F])
    positions: dict[str, str] = {}
    while len(positions) < count:
        board = chess.Board()
        plies = int(rng.integers(40, SELF_PLAY_MAX_PLIES + 1))
        for _ in range(plies):
            if board.is_game_over(claim_draw=False):
                break
            board.push(_greedy_move(board, rng))
            positions.setdefault(position_key(board), board.fen())
    return positions


def split_counts(n: int) -> tuple[int, int, int]:
    """Return the (train, val, test) sizes for n positions (80/10/10, rounded)."""
    n_val = int(round(n * SPLIT_SHARES[1]))
    n_test = int(round(n * SPLIT_SHARES[2]))
    return n - n_val - n_test, n_val, n_test


def sample_positions(candidates: dict[str, str], count: int, seed: int) -> list[Position]:
    """Sample ``count`` distinct positions at random (seeded) and split them 80/10/10.

    Args:
        candidates: Position key -> full FEN, in a deterministic order.
        count: How many positions to draw.
        seed: Seed of the draw.

    Raises:
        NotEnoughPositionsError: If fewer usable candidates than ``count`` exist.
    """
    from twin.scenes.builder import POOL_COUNTS

    usable = [fen for fen in candidates.values() if fits_pool(fen, POOL_COUNTS)]
    if count > len(usable):
        raise NotEnoughPositionsError(
            f"asked for {count} positions, but there are only {len(usable)} distinct usable "
            f"positions ({len(candidates) - len(usable)} more need more pieces than the pool)")
    rng = np.random.default_rng([seed, 0x9051])
    chosen = rng.choice(len(usable), size=count, replace=False)
    n_train, n_val, _ = split_counts(count)
    splits = [SPLITS[0]] * n_train + [SPLITS[1]] * n_val + [SPLITS[2]] * (count - n_train - n_val)
    return [Position(usable[int(i)], split) for i, split in zip(chosen, splits)]


def dataset_positions(count: int, seed: int, pgn: str | os.PathLike | None = None) -> list[Position]:
    """Return a data set's positions: from a PGN file, or from self-play without one.

    Raises:
        PgnError: For a missing or unparsable PGN file.
        NotEnoughPositionsError: If the source has fewer distinct usable positions than asked.
    """
    if count <= 0:
        raise NotEnoughPositionsError(f"the number of positions must be positive, got {count}")
    if pgn is not None:
        candidates = pgn_positions(pgn)
    else:
        candidates = self_play_positions(max(3 * count, count + 50), seed)
    return sample_positions(candidates, count, seed)
