"""What happened, from the simulator's truth: held, lifted, placed, knocked over, disturbed.

The robot acts on its belief; rewards and episode ends are the simulator's judgement, as the
grasp benchmark scores its trials (:func:`twin.closedloop.trial.score`) with the tolerances
``twin move`` verifies by (:mod:`twin.core.motion_config`): a piece is knocked over beyond
:data:`~twin.core.motion_config.UPRIGHT_TOLERANCE_DEG` of tilt, disturbed once it moved further
than :data:`~twin.core.motion_config.DISPLACEMENT_TOLERANCE` from where the episode began, placed
when upright with its axis within :data:`~twin.core.motion_config.PLACE_TOLERANCE` of a square's
centre.
"""

from __future__ import annotations

import chess
import numpy as np

from twin.closedloop.trial import score
from twin.core import motion_config
from twin.perception.localization_scene import true_board_pose
from twin.robot.grasp_check import finger_contacts
from twin.robot.verify import tilt_deg
from twin.scenes.builder import TwinScene

#: m, twin default: a grasped piece counts as lifted once its base is this far above the board.
LIFT_HEIGHT = 0.05
#: m: a placed piece rests on the board: its base at most this far above the board's top.
RESTING_HEIGHT = 0.003
#: m/s: ... and slower than this.
RESTING_SPEED = 0.02


class Scoring:
    """The truth's view of one episode's pieces.

    Args:
        scene: The scene (its data is the physics).
        piece: Placement name of the piece the task is about.
    """

    def __init__(self, scene: TwinScene, piece: str) -> None:
        self.scene = scene
        self.piece = piece
        self.others = [p.name for p in scene.placements if p.name != piece]
        self.start: dict[str, np.ndarray] = {}
        self.disturbed: set[str] = set()

    def begin(self) -> None:
        """Remember where every piece stands at the start of an episode."""
        self.start = {n: self.scene.piece_pose(n)[0] for n in self.others}
        self.disturbed = set()

    def held(self) -> bool:
        """Whether both fingers touch the task's piece."""
        left, right = finger_contacts(self.scene.model, self.scene.data, self.piece)
        return left and right

    def height(self) -> float:
        """Height of the task piece's base above the board's top (m)."""
        return float(self.scene.piece_pose(self.piece)[0][2] - true_board_pose(self.scene).z)

    def lifted(self) -> bool:
        """Whether the task's piece is held and lifted (:data:`LIFT_HEIGHT`)."""
        return self.held() and self.height() >= LIFT_HEIGHT

    def placed(self, target: chess.Square) -> bool:
        """Whether the task's piece stands on ``target``, let go and at rest."""
        _, failure, _, _ = score(self.scene, self.piece, target, {}, None, "")
        if failure or any(finger_contacts(self.scene.model, self.scene.data, self.piece)):
            return False
        body = self.scene.data.body(self.scene.piece_body(self.piece))
        speed = float(np.linalg.norm(body.cvel[3:]))
        return self.height() <= RESTING_HEIGHT and speed < RESTING_SPEED

    def knocked_over(self) -> str:
        """Return the name of a piece knocked over (the task's piece unless held), or ""."""
        for name in [self.piece] + self.others:
            if name == self.piece and self.held():
                continue
            if tilt_deg(self.scene.piece_pose(name)[1]) > motion_config.UPRIGHT_TOLERANCE_DEG:
                return name
        return ""

    def newly_disturbed(self) -> list[str]:
        """Return the other pieces that moved beyond the tolerance since the last call."""
        new = [n for n in self.others if n not in self.disturbed and float(np.linalg.norm(
            self.scene.piece_pose(n)[0] - self.start[n])) > motion_config.DISPLACEMENT_TOLERANCE]
        self.disturbed.update(new)
        return new
