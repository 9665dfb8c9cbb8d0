"""A scripted grasp from the observations alone: the believed board pose and known geometry.

It never reads the simulator: the piece is believed at its square's centre on the localized
board, shifted by the robot's system-error compensation (:data:`twin.config.SYSTEM_ERROR_COMPENSATION`,
what the real robot adds to its targets), and grasped at the piece's grasp height
(:func:`twin.core.grasp_geometry.grasp_height`) with the fingers closing along the ranks.
"""

from __future__ import annotations

import chess
import numpy as np

from twin import board_geometry, config
from twin.core import grasp_geometry, motion_config
from twin.envs.spec import MAX_STEP
from twin.envs.task import board_pose_of

#: m: how close the TCP must come to a waypoint before the next phase.
REACHED = 0.0015


class ScriptedGrasp:
    """Approach above the piece, descend, close, lift (``ee_delta`` actions)."""

    def __init__(self, square: str = "d4", piece_type: chess.PieceType = chess.PAWN) -> None:
        self.square = chess.parse_square(square)
        self.piece_type = piece_type
        self.phase = "approach"
        self.closing = 0

    def waypoints(self, obs) -> dict[str, np.ndarray]:
        pose = board_pose_of(obs["believed_board_pose"])
        xy = board_geometry.square_centre_world(self.square, pose)[:2] + np.asarray(
            config.SYSTEM_ERROR_COMPENSATION)
        grasp_z = pose.z + grasp_geometry.grasp_height(self.piece_type)
        above = grasp_z + motion_config.APPROACH_CLEARANCE
        return {"approach": np.array([*xy, above]), "descend": np.array([*xy, grasp_z]),
                "lift": np.array([*xy, above])}

    def __call__(self, obs) -> np.ndarray:
        tcp = obs["tcp_pose"]
        points = self.waypoints(obs)
        gripper = 1.0
        if self.phase in ("approach", "descend"):
            goal = points[self.phase]
            if np.linalg.norm(goal - tcp[:3]) < REACHED:
                self.phase = "descend" if self.phase == "approach" else "close"
        if self.phase == "close":
            goal, gripper = points["descend"], 0.0
            self.closing += 1
            if self.closing >= 12:  # 0.48 s at 25 Hz: the fingers have stopped on the piece
                self.phase = "lift"
        if self.phase == "lift":
            goal, gripper = points["lift"], 0.0
        delta = np.clip(goal - tcp[:3], -MAX_STEP, MAX_STEP)
        return np.array([*delta, 0.0, gripper])  # the hover pose's yaw: closing along the ranks
