"""What the robot believes about the world, the only thing its motion is planned from.

The simulator's truth (MuJoCo's data) is for physics, rendering and scoring. The robot plans
from a :class:`WorldModel`: the board pose it localized, where it believes each piece stands
(its square's centre, as the real robot assumes, unless a look corrected it), where its reserve
pieces wait (the layout it set up), and the system-error compensation it adds to every target
(the paper's robot: 5.5 mm along x, 10 mm along y, :data:`twin.config.SYSTEM_ERROR_COMPENSATION`).

:meth:`WorldModel.oracle` is the truth's world model (the board where the scene was built):
``twin move --belief truth`` and tests that need the oracle use it. The localized world model is
built a floor above, where perception and motion meet (:mod:`twin.closedloop.belief`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import chess
import numpy as np

from twin import config
from twin.board_geometry import square_centre_world
from twin.scenes.builder import TwinScene


def _reserve_layout(scene: TwinScene) -> dict[str, tuple[float, float]]:
    """Return where the robot laid out its reserve pieces (the scene's placements, not physics)."""
    return {p.name: p.xy for p in scene.placements if p.square is None}


@dataclass(frozen=True)
class WorldModel:
    """The robot's belief.

    Attributes:
        board_pose: The board pose the robot believes.
        piece_xy: Placement name -> believed world (x, y) of a piece that does not stand at its
            square's centre (reserve pieces, and pieces a look has found off their centre).
        compensation: World (dx, dy) the robot adds to every commanded target (m).
        source: Where the belief comes from (``truth`` or ``localized``), for reports.
    """

    board_pose: config.BoardPose
    piece_xy: dict[str, tuple[float, float]] = field(default_factory=dict)
    compensation: tuple[float, float] = (0.0, 0.0)
    source: str = "truth"

    @classmethod
    def oracle(cls, scene: TwinScene) -> "WorldModel":
        """Return the truth's world model: the scene's board pose, the reserve as laid out."""
        return cls(scene.config.board_pose, _reserve_layout(scene), source="truth")

    @classmethod
    def localized(cls, scene: TwinScene, board_pose: config.BoardPose,
                  compensation: tuple[float, float] = (0.0, 0.0)) -> "WorldModel":
        """Return a belief with a localized board; the reserve as the robot laid it out."""
        return cls(board_pose, _reserve_layout(scene), tuple(float(v) for v in compensation),
                   "localized")

    def square_xy(self, square: chess.Square) -> np.ndarray:
        """Return the believed world (x, y) of a square's centre."""
        return square_centre_world(square, self.board_pose)[:2]

    def piece_at(self, name: str, square: chess.Square | None) -> np.ndarray:
        """Return where the robot believes a piece stands (its square's centre by default)."""
        if name in self.piece_xy:
            return np.asarray(self.piece_xy[name], dtype=float)
        if square is None:
            raise KeyError(f"no believed position for the off-board piece {name!r}")
        return self.square_xy(square)

    def with_piece(self, name: str, xy) -> "WorldModel":
        """Return this belief with a piece's position corrected (after a look)."""
        return replace(self, piece_xy={**self.piece_xy, name: (float(xy[0]), float(xy[1]))})

    def recalibrated(self, board_shift_xy) -> "WorldModel":
        """Return this belief with the board moved back by a measured calibration error.

        A calibration error moves the localized board by a world vector; the robot that has
        measured it (:mod:`twin.closedloop.finger_check`) subtracts it and, having measured
        what the fixed system-error compensation stands for, adds no compensation.
        """
        dx, dy = (float(v) for v in board_shift_xy)
        pose = replace(self.board_pose, x=self.board_pose.x - dx, y=self.board_pose.y - dy)
        return replace(self, board_pose=pose, compensation=(0.0, 0.0))

    def commanded_offset(self) -> np.ndarray:
        """Return the (3,) world offset the robot adds to its targets (the compensation)."""
        return np.array([self.compensation[0], self.compensation[1], 0.0])

    def to_dict(self) -> dict:
        """Return a JSON-ready summary (mm and degrees)."""
        pose = self.board_pose
        return {"source": self.source,
                "board_pose": {"x_mm": pose.x * 1e3, "y_mm": pose.y * 1e3, "z_mm": pose.z * 1e3,
                               "yaw_deg": float(np.degrees(pose.yaw))},
                "compensation_mm": [c * 1e3 for c in self.compensation],
                "corrected_pieces": {k: [v[0] * 1e3, v[1] * 1e3] for k, v in self.piece_xy.items()
                                     if not k.startswith("reserve")}}
