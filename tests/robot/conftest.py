"""Fixtures of the robot's tests: one planner for the session, runners on copies of a scene.

A :class:`~twin.robot.runner.MotionRunner` prepares a *copy* of the scene it is given, so runners
of the start position are made from the session's ``start_scene`` without building it again;
the planner (its IK model) is shared, as the benchmarks share it (planning is deterministic).
"""

from __future__ import annotations

import chess
import pytest


@pytest.fixture(scope="session")
def planner():
    """One arm planner for the session (robot-only IK; stateless between plans)."""
    from twin.robot.arm_planner import ArmPlanner

    return ArmPlanner()


@pytest.fixture(scope="session")
def make_runner(start_scene, planner):
    """Return ``make(fen=STARTING_FEN, speed=1.0, **scene_config)``: a fresh runner."""
    from twin.robot.runner import MotionRunner
    from twin.scenes.builder import SceneConfig, build_scene

    def make(fen: str = chess.STARTING_FEN, speed: float = 1.0, **scene_config) -> MotionRunner:
        if fen == chess.STARTING_FEN and not scene_config:
            scene = start_scene
        else:
            scene = build_scene(SceneConfig(fen=fen, **scene_config))
        return MotionRunner(scene, speed=speed, planner=planner)

    return make
