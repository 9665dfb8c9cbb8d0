"""Positions for the tests of the pure chess cores: random legal playouts and crafted FENs."""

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


# Positions with every special move on offer: both castlings for both sides, en passant for both
# sides, promotions with and without capture for both sides.
CRAFTED_FENS = [
    "r3k2r/pppq1ppp/2n2n2/4p3/4P3/2N2N2/PPPQ1PPP/R3K2R w KQkq - 0 1",
    "r3k2r/pppq1ppp/2n2n2/4p3/4P3/2N2N2/PPPQ1PPP/R3K2R b KQkq - 0 1",
    "rnbqkbnr/ppp1p1pp/8/3pPp2/8/8/PPPP1PPP/RNBQKBNR w KQkq f6 0 3",
    "rnbqkbnr/pppp1ppp/8/8/3PpP2/8/PPP1P1PP/RNBQKBNR b KQkq d3 0 3",
    "1r2k3/2P5/8/8/8/8/5p2/3K2R1 w - - 0 1",
    "1r2k3/2P5/8/8/8/8/5p2/3K2R1 b - - 0 1",
]
