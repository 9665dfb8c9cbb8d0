"""Closed-loop re-centring: look at the piece before descending and correct the grasp point.

From the approach pose above the square (the first point of the grasp), the arm makes a short
move at the same height that brings the hand camera over the piece as the robot believes it,
the hand turned as it was for the localization (from the approach pose itself the fingers hide
much of a small piece), and the camera takes a depth image, back-projected through the camera
the robot believes (:mod:`twin.closedloop.depth_view`: no truth). The points that stand above
the believed board by the upper half of the piece's height are kept within
:data:`SEARCH_RADIUS` of where the piece was believed, and the centroid of the top
:data:`TOP_BAND` of them is the piece's axis: the pawn's ball and the king's cross sit on it.
The fingers, higher than any piece at the approach pose, are left out by the height window.

Through the believed camera alone, the look's estimate carries the calibration's error, as the
localized board does: it finds the piece relative to the square, not relative to the fingers.
Given a :class:`~twin.closedloop.finger_check.GripperModel`, the same depth image also shows the
hand and the right finger, and :func:`~twin.closedloop.finger_check.measure` finds the
calibration's translation error from them; the piece's estimate is then taken through the
corrected camera, and :func:`~twin.closedloop.finger_check.recalibrated` corrects the localized
board by the same error, turned into the hover view's frame. The measurement replaces the
paper's compensation (which corrects the same system error by a fixed amount), so the
recalibrated belief adds none.
"""

from __future__ import annotations

from dataclasses import dataclass

import chess
import numpy as np

from twin import config
from twin.closedloop.depth_view import SIZE as LOOK_SIZE
from twin.closedloop.depth_view import take_depth_view
from twin.closedloop.error_model import ErrorDraw
from twin.closedloop.finger_check import GripperModel, HandEyeCheck, measure
from twin.core.plan import Step
from twin.robot.runner import MotionRunner
from twin.robot.waypoints import step_chain
from twin.robot.world_model import WorldModel
from twin.scenes.builder import TwinScene
from twin.scenes.render import SceneRenderer

#: m: how far from its believed position the piece is looked for.
SEARCH_RADIUS = 0.035
#: m: the top band of the piece's points whose centroid is its axis.
TOP_BAND = 0.004
#: Fewest points that make a look.
MIN_POINTS = 20


@dataclass(frozen=True)
class Look:
    """What one look found.

    Attributes:
        found: Whether the piece was seen.
        xy: Its estimated world (x, y) (the believed position if not found); with a hand-eye
            check that found the gripper, through the corrected camera (the frame of
            :func:`~twin.closedloop.finger_check.recalibrated`'s belief).
        points: How many points the estimate rests on.
        hand_eye: The hand-eye check of the same image (None: not made).
        calibration_optical: The calibration's translation error the check measured, in the
            camera's optical frame (m; None without a check that found the gripper).
    """

    found: bool
    xy: tuple[float, float]
    points: int
    hand_eye: HandEyeCheck | None = None
    calibration_optical: tuple[float, float, float] | None = None

    def to_dict(self) -> dict:
        out = {"found": self.found, "xy_mm": [v * 1e3 for v in self.xy], "points": self.points}
        if self.hand_eye is not None:
            out["hand_eye"] = self.hand_eye.to_dict()
        return out


def look_at_piece(scene: TwinScene, renderer: SceneRenderer, draw: ErrorDraw,
                  believed_xy: np.ndarray, board_z: float, piece_type: chess.PieceType,
                  rng: np.random.Generator, gripper: GripperModel | None = None) -> Look:
    """Estimate a piece's position from one depth image of the hand camera (see the module).

    Args:
        scene: The scene, its arm where the look is taken.
        renderer: The scene's renderer.
        draw: The trial's errors (the believed camera and intrinsics).
        believed_xy: Where the robot believes the piece stands (world x, y).
        board_z: The believed board height (m).
        piece_type: The piece the robot expects there.
        rng: Generator of the depth noise.
        gripper: The robot's model of its gripper: check the calibration on it and take the
            piece through the corrected camera (None: the believed camera as it is).
    """
    view = take_depth_view(scene, renderer, draw, rng, LOOK_SIZE)
    points = view.world_points()
    check, optical = None, None
    if gripper is not None:
        check, optical = measure(view, scene.data, gripper, draw.arm_board)
        if check.found:
            points = points - check.offset
            believed_xy = np.asarray(believed_xy, dtype=float) - check.offset[:2]
    piece_height = config.PIECE_DIMENSIONS[piece_type][0]
    rise = points[:, 2] - board_z
    near = np.hypot(points[:, 0] - believed_xy[0], points[:, 1] - believed_xy[1]) < SEARCH_RADIUS
    piece = points[near & (rise > 0.5 * piece_height) & (rise < piece_height + 0.015)]
    if len(piece) < MIN_POINTS:
        return Look(False, (float(believed_xy[0]), float(believed_xy[1])), int(len(piece)),
                    check, optical)
    top = piece[piece[:, 2] > piece[:, 2].max() - TOP_BAND]
    xy = top[:, :2].mean(axis=0)
    return Look(True, (float(xy[0]), float(xy[1])), int(len(top)), check, optical)


def recentre(runner: MotionRunner, renderer: SceneRenderer, draw: ErrorDraw, world: WorldModel,
             step: Step, name: str, offset: np.ndarray, rng: np.random.Generator,
             hand_yaw: float, camera_from_tcp: np.ndarray,
             gripper: GripperModel | None = None) -> Look:
    """Go to the approach pose, bring the camera over the piece, look (see the module).

    The camera is brought over the piece with the hand at its hover yaw (``hand_yaw``), so that
    the camera looks as it did when it localized the board: a calibration error then moves the
    look's estimate as it moved the localized board, and the system-error compensation holds for
    both. Where the camera stands relative to the TCP at that yaw (``camera_from_tcp``) comes
    from the arm's forward kinematics (the robot's model of itself), the piece's believed
    position from ``world``; ``gripper`` adds the hand-eye check (:func:`look_at_piece`).
    """
    scene = runner.scene
    believed = world.piece_at(name, step.source)
    chain = step_chain(step, name, world.board_pose, source_xy=believed, offset=offset)
    runner.transit(runner.planner.plan(chain, runner.executor.arm_q()).q_start)
    point = np.array([believed[0] - camera_from_tcp[0] + offset[0],
                      believed[1] - camera_from_tcp[1] + offset[1], chain.start[2]])
    candidates = runner.planner.start_candidates(point, runner.executor.arm_q(),
                                                 yaws=(hand_yaw,))
    if candidates:
        runner.transit(candidates[0][0], "look")
    return look_at_piece(scene, renderer, draw, believed, world.board_pose.z,
                         step.piece.piece_type, rng, gripper)
