"""Positions from random legal playouts, shared by the tests of the pure chess cores."""

import random

import chess


def random_playout_positions(seed: int, games: int = 50, plies: int = 60) -> list[chess.Board]:
    """Return every position of seeded random legal playouts from the start position."""
    rng = random.Random(seed)
    positions = []
    for _ in range(games):
        board = chess.Board()
        for _ in range(plies):
            if board.is_game_over():
                break
            positions.append(board.copy(stack=False))
            board.push(rng.choice(list(board.legal_moves)))
    return positions
