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


def test_a_side_view_is_taken_with_the_arm_in_its_pose(start_scene):
    """Given the robot, the side view's reading moves the arm there and back (simulated)."""
    import numpy as np

    from twin.game.sight import ModelsReader
    from twin.kinematics.views import view_arm_qpos
    from twin.robot.runner import MotionRunner

    runner = MotionRunner(start_scene)
    poses = []
    transit = runner.transit
    runner.transit = lambda q, label="transit", collisions=None: (
        poses.append(np.array(q)), transit(q, label, collisions))
    read = ModelsReader(runner.scene, shipped.shipped_models(), runner.scene.config.board_pose,
                        size=(480, 270), rng=np.random.default_rng(0), runner=runner)
    try:
        start = runner.time
        read(0)
        assert runner.time == start and poses == []  # the ready view: the arm is there
        got = read(1)
    finally:
        read.close()
    assert read.last["view"] == "side_left" and len(poses) == 2
    assert np.allclose(poses[0], view_arm_qpos("side_left")) and np.allclose(poses[1], runner.home)
    assert runner.time > start and np.allclose(runner.executor.arm_q(), runner.home, atol=0.01)
    assert sum(1 for _ in got.piece_map()) >= 28  # a board read at all from over there
