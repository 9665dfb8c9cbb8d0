"""The ``models`` perception (twin.game.sight) with the shipped classifiers."""

from __future__ import annotations

import chess
import pytest

from twin.perception import shipped


@pytest.mark.slow
def test_the_shipped_classifiers_read_a_rendered_game_position():
    """A position of a game, rendered from the robot's ready view at the ZED2's size through the
    sensor model, as the game reads it (twin.game.sight, the board at its true pose)."""
    import numpy as np

    from twin.game.sight import ModelsReader
    from twin.scenes.builder import build_scene

    fen = "r1bqkb1r/pppp1ppp/2n2n2/4p3/2B1P3/5N2/PPPP1PPP/RNBQK2R w KQkq - 4 4"
    scene = build_scene(fen=fen)
    read = ModelsReader(scene, shipped.shipped_models(), scene.config.board_pose,
                        rng=np.random.default_rng(0))
    try:
        got = read(0)
    finally:
        read.close()
    truth = chess.Board(fen)
    wrong = [chess.square_name(sq) for sq in chess.SQUARES if got.piece_at(sq) != truth.piece_at(sq)]
    assert wrong == []
