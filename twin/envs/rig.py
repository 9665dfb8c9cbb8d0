"""A task's scene and what drives and sees it: built once per environment from the project's parts.

The scene is the project's MjSpec table scene (:func:`twin.scenes.builder.build_scene`), made
ready for motion (:func:`twin.robot.sim_setup.prepare_scene`: gravity compensation, the
force-limited grasp), with the arm at its start pose and the gripper open. Beside it: the
project's renderer (:class:`~twin.scenes.render.SceneRenderer`, which the hand camera's images
come from), its executor (:class:`~twin.robot.executor.Executor`: the servos' feed-forward and
the physics health checks), the robot's own IK of the hand pointing down
(:class:`~twin.kinematics.hand.HandIK` on the robot-only model) and, for a localized belief, the
clean hover capture the robot localizes from (:class:`~twin.closedloop.belief.HoverCapture`).

dm-control's PyMJCF is not used to compose the scene: the project's MjSpec builder composes and
compiles it (the compile alone about 0.3 s), PyMJCF cannot even read it back (MjSpec's attach
prefix ``panda/`` puts PyMJCF's scoping separator in the Panda's names), and the scene would
then exist twice.

The clean hover capture depends only on the scene as built (the markers, the board, the pieces
where they were placed): environments of the same scene in one process share it, as the grasp
benchmark's trials of one condition do (it takes some 3 s at the ZED2's 1080p on a software
renderer).
"""

from __future__ import annotations

from dataclasses import dataclass

import chess
import numpy as np

from twin.closedloop.belief import HoverCapture
from twin.envs.options import EnvOptions
from twin.kinematics.hand import HandIK
from twin.kinematics.model import kinematic_model
from twin.robot.executor import Executor
from twin.robot.sim_setup import prepare_scene
from twin.scenes.builder import SceneConfig, TwinScene, build_scene
from twin.scenes.render import SceneRenderer

#: Clean hover captures by scene (position, offsets, Panda model): see the module docstring.
_CAPTURES: dict[tuple, HoverCapture] = {}
#: How many scenes' captures a process keeps.
_CAPTURES_KEPT = 4


@dataclass
class Rig:
    """One environment's scene and its machinery (see the module docstring).

    Attributes:
        scene: The prepared scene; its data is the physics the environment steps.
        renderer: Renders the hand camera (and any other view) of the scene.
        executor: Steps the physics with the servos' feed-forward and health checks.
        ik: The robot's IK of the hand pointing down (its model of itself).
        capture: The clean hover capture (None for a belief from the truth).
        initial: (qpos, ctrl) of the scene as built: the start of every episode.
    """

    scene: TwinScene
    renderer: SceneRenderer
    executor: Executor
    ik: HandIK
    capture: HoverCapture | None
    initial: tuple[np.ndarray, np.ndarray]

    def close(self) -> None:
        """Free the renderer's GL contexts."""
        self.renderer.close()


def _capture(scene: TwinScene, renderer: SceneRenderer, key: tuple) -> HoverCapture:
    if key not in _CAPTURES:
        if len(_CAPTURES) >= _CAPTURES_KEPT:
            _CAPTURES.pop(next(iter(_CAPTURES)))
        _CAPTURES[key] = HoverCapture.take(scene, renderer)
    return _CAPTURES[key]


def build_rig(board: chess.Board, offsets: dict[chess.Square, tuple[float, float]],
              options: EnvOptions) -> Rig:
    """Build a task's scene and machinery.

    Args:
        board: The position on the board.
        offsets: Board-frame (dx, dy) of pieces from their square centres (m).
        options: The task's options (start pose, belief, Panda model).
    """
    cfg = SceneConfig(fen=board.fen(), offsets=dict(offsets), reserve=False,
                      arm_pose=options.start, panda_path=options.panda_path)
    scene = prepare_scene(build_scene(cfg))
    renderer = SceneRenderer(scene)
    capture = None
    if options.belief == "localized":
        key = (board.board_fen(), tuple(sorted(offsets.items())), options.panda_path)
        capture = _capture(scene, renderer, key)
    ik = HandIK(kinematic_model(options.panda_path))
    initial = (scene.data.qpos.copy(), scene.data.ctrl.copy())
    return Rig(scene, renderer, Executor(scene), ik, capture, initial)
