"""The ``models`` perception: the robot reads the board through its camera and its classifiers.

Each reading renders a robot view of the physics state as it stands, through the capture model
(auto exposure, the sensor's noise: :mod:`twin.scenes.sensor`), projects the board the robot
believes (its localized pose) into the image, and recognizes the placement with the trained
classifiers (:class:`twin.perception.recognize.Recognizer`: crops, occupancy, pieces, decode).
What it returns is only the placement; :func:`twin.game.perceive.perceive` checks it.

The readings follow the real robot's retries: the ``ready`` view first, then the side views
(left, then right), then the ``ready`` view again at another exposure (:data:`READINGS`).
Given the robot (``runner``), the arm goes to a side view's pose, the hand camera takes the
image there, and the arm comes back to the ready pose: the trip is simulated and its seconds
counted. Without it (tests), the side view is rendered from its fixed camera, the arm left at
rest. A retry decides on the evidence of all the turn's readings so far (their log-likelihoods
added, as if their errors were independent: the ready view at another exposure is not
independent of the first, so the sum overstates the certainty a little; the games count every
undetected error, which is how that is checked).
"""

from __future__ import annotations

import os
from collections.abc import Callable

import chess
import numpy as np

from twin import config
from twin.board_geometry import world_to_board
from twin.scenes.builder import TwinScene

#: (view, exposure factor on the metered one) of each reading in turn.
READINGS = (("ready", 1.0), ("side_left", 1.0), ("side_right", 1.0), ("ready", 0.7))
#: The capture size of the real robot's camera (the ZED2's HD1080).
CAPTURE_SIZE = (config.CAMERA_WIDTH, config.CAMERA_HEIGHT)


class ModelsReader:
    """Reads the board of a scene with trained classifiers (see the module docstring).

    Args:
        scene: The simulated world (rendered as it stands at each reading).
        models_dir: The classifiers' folder (``occupancy`` and ``piece`` checkpoints).
        board_pose: The board pose the robot believes (its localization).
        size: Capture size (width, height).
        rng: The sensor noise's generator.
        decode: The recognizer's decoder (``valid``: the most probable reachable placement).
        use_game: Read a position one move can reach when the last one is given (the default);
            False reads the decoder's placement whatever the game (the check alone judges it).
        runner: The robot (:class:`twin.robot.runner.MotionRunner`), which takes the side views
            in their poses; None renders them from their fixed cameras.
        panda: The Panda model's folder, for the views' arm poses (None: the bundled one).

    Raises:
        twin.perception.errors.CheckpointError: A missing or corrupt checkpoint.
    """

    def __init__(self, scene: TwinScene, models_dir: str | os.PathLike,
                 board_pose: config.BoardPose, size: tuple[int, int] = CAPTURE_SIZE,
                 rng: np.random.Generator | None = None, decode: str = "valid",
                 use_game: bool = True, runner=None, panda=None) -> None:
        from twin.perception.recognize import Recognizer
        from twin.scenes.render import SceneRenderer

        self.recognizer = Recognizer(models_dir, device="cpu", decode=decode)
        self.use_game = use_game
        self.scene = scene
        self.board_pose = board_pose
        self.size = size
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.renderer = SceneRenderer(scene)
        self.runner = runner
        self.panda = panda
        #: What the last reading saw: view, exposure and the reading's seconds per stage.
        self.last: dict = {}
        #: The candidates' log-likelihoods summed over this turn's readings so far.
        self.evidence: dict | None = None

    def capture(self, view: str, factor: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Render a view at the metered exposure times ``factor``; return (image, K, T)."""
        from twin.scenes.lights import SceneLights
        from twin.scenes.render import extrinsics, intrinsics
        from twin.scenes.sensor import add_noise, auto_exposure

        width, height = self.size
        lights = SceneLights(self.scene)
        try:
            exposure = auto_exposure(self.renderer, view, lights) * factor
            lights.set_exposure(exposure)
            image = self.renderer.render(view, width, height)
        finally:
            lights.restore()
        image = add_noise(image, config.IMAGE_NOISE_LEVELS, self.rng)
        K = intrinsics(self.scene, view, width, height).matrix()
        return image, K, extrinsics(self.scene, view)

    def __call__(self, attempt: int, previous: chess.Board | None = None, moved: bool = False
                 ) -> chess.BaseBoard | None:
        """Read the board at the given attempt (0: ready view; see :data:`READINGS`).

        Without ``previous`` the placement is the decoder's. With it (the robot's own last
        position), the reading is the position among ``previous`` and its legal successors
        that the image shows (:func:`twin.perception.successor.read_successor`), or None when
        the image does not say clearly which (``self.last["successor"]`` says why); ``moved``
        (the human's turn is over) leaves "nothing moved" out of the candidates. The readings of
        one look at the board (attempts 1, 2, ... after attempt 0) add up their evidence
        (``prior`` of :func:`~twin.perception.successor.read_successor`): a retry from the side
        view or at another exposure decides with what the earlier views saw.
        """
        from twin.perception.projection import project_board
        from twin.perception.successor import read_successor

        view, factor = READINGS[min(attempt, len(READINGS) - 1)]
        if view != "ready" and self.runner is not None:
            image, K, T = self._capture_there(view, factor)
        else:
            image, K, T = self.capture(view, factor)
        reading = self.recognizer.read(image, project_board(self.board_pose, K, T))
        self.last = {"view": view, "exposure_factor": factor,
                     "decoded": reading.recognition.placement_fen,
                     "seconds": {k: round(v, 4) for k, v in reading.seconds.items()}}
        if previous is None or not self.use_game:
            return chess.BaseBoard(reading.recognition.placement_fen)
        if attempt == 0:
            self.evidence = None
        camera_xy = world_to_board(T[:3, 3], self.board_pose)[:2]
        decision = read_successor(reading.occupancy, reading.pieces, reading.classes, previous,
                                  include_previous=not moved, prior=self.evidence,
                                  camera_xy=camera_xy)
        self.evidence = decision.evidence
        self.last["successor"] = decision.to_dict()
        self.last["successor"]["readings_fused"] = attempt + 1
        return chess.BaseBoard(decision.best.board.board_fen()) if decision.sure else None

    def _capture_there(self, view: str, factor: float):
        """Take a side view with the hand camera in its pose: there, the image, back."""
        from twin.kinematics.views import view_arm_qpos

        runner = self.runner
        runner.transit(view_arm_qpos(view, self.panda), "look")
        runner.executor.hold(config.CAPTURE_SETTLE_S)
        try:
            return self.capture("hand", factor)
        finally:
            runner.transit(runner.home, "look")

    def close(self) -> None:
        self.renderer.close()


def reader(scene: TwinScene, models_dir, board_pose, size=CAPTURE_SIZE,
           rng: np.random.Generator | None = None) -> Callable[[int], chess.BaseBoard]:
    """Return the ``models`` reader of a scene (close it with ``.close()``)."""
    return ModelsReader(scene, models_dir, board_pose, size, rng)
