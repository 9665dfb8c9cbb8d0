"""Facts of the real OpenChessRobot, in one place.

Every number that describes the physical robot, its board, its pieces or its camera lives here,
with its source. "SPEC" is ``shared/SPEC.md`` (the paper, Zhang et al., "An Open-Source Reproducible
Chess Robot for Human-Robot Interaction Research", and the robot's public code). Numbers marked
"twin default" are not given by the paper: the twin makes them parameters with the stated default.

Frames used throughout the package:

* **world**: the robot base (Panda ``link0``) at the origin, z up, the table top at z = 0. The
  robot looks along +y, towards the board ("up" in the paper's grasp table is +y).
* **board**: origin at the centre of the playing area on the board's top surface; +x towards the
  h-file, +y towards rank 8. Rank 1 is nearest the robot, which plays White, so the a-file is on
  the robot's left (-x).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import chess

# --------------------------------------------------------------------------------------------
# Board and markers (SPEC, "Board and markers")
# --------------------------------------------------------------------------------------------
BOARD_SIZE = 0.480  # m, outer side of the square board (SPEC)
SQUARE_SIZE = 0.050  # m, one square (SPEC)
PLAYING_AREA = 8 * SQUARE_SIZE  # m, 0.400 (SPEC)
BORDER = (BOARD_SIZE - PLAYING_AREA) / 2  # m, 0.040 each side (SPEC)
BOARD_THICKNESS = 0.015  # m, twin default (the paper is silent)
BOARD_NEAR_EDGE_FROM_BASE = 0.160  # m, near board edge to robot base (SPEC)
BOARD_FAR_RANK_LIMIT = 0.650  # m, the far rank stays within this distance (SPEC)

ARUCO_DICT = "DICT_4X4_50"  # SPEC
MARKER_SIZE = 0.025  # m, marker side (SPEC)
# Marker id at each board corner (SPEC): id 1 at a1, 2 at h1, 3 at h8, 4 at a8.
MARKER_IDS = {"a1": 1, "h1": 2, "h8": 3, "a8": 4}
# Twin default: each marker is centred in the 40 mm x 40 mm corner patch of the border.
MARKER_CENTRE_FROM_EDGE = BORDER / 2

# --------------------------------------------------------------------------------------------
# Pieces (SPEC, "Pieces (Staunton No. 4)"): (height, base width) in metres.
# --------------------------------------------------------------------------------------------
PIECE_DIMENSIONS: dict[int, tuple[float, float]] = {
    chess.PAWN: (0.040, 0.020),  # SPEC
    chess.ROOK: (0.044, 0.030),  # SPEC default
    chess.KNIGHT: (0.052, 0.030),  # SPEC default
    chess.BISHOP: (0.058, 0.030),  # SPEC default
    chess.QUEEN: (0.068, 0.036),  # SPEC default
    chess.KING: (0.078, 0.040),  # SPEC
}
PIECE_DENSITY = 1100.0  # kg/m^3, twin default: weighted boxwood / plastic pieces (about 10-40 g)
PIECE_FRICTION = 0.6  # twin default, felt base on a lacquered board

# --------------------------------------------------------------------------------------------
# Camera (SPEC, "Camera"): ZED2 left lens, HD1080.
# --------------------------------------------------------------------------------------------
CAMERA_WIDTH = 1920  # px (SPEC)
CAMERA_HEIGHT = 1080  # px (SPEC)
CAMERA_FOVY_DEG = 54.0  # deg, vertical field of view (SPEC; about 85 deg horizontal at 16:9)
LOCALIZATION_CAPTURES = 5  # SPEC: averages the marker positions over 5 captures
# Hand-eye transform of the real robot (SPEC): intrinsic Z-X-Y Euler angles in degrees and a
# translation in metres, of the camera's optical frame (OpenCV convention: z forward, y down)
# in the Panda flange frame (franka_ros ``panda_link8``, 0.107 m along link7's z axis).
HAND_EYE_EULER_ZXY_DEG = (45.0, 2.5, 0.0)
HAND_EYE_TRANSLATION = (-0.06, -0.06, 0.02)
FLANGE_OFFSET = 0.107  # m, link7 origin to flange along z (Franka Panda kinematics)

# --------------------------------------------------------------------------------------------
# Gripper (SPEC, "Motion"): the printed fingers replace the Franka fingers.
# --------------------------------------------------------------------------------------------
FINGER_SIZE = (0.025, 0.0797, 0.021)  # m: width (across), length (down), depth (SPEC)
GRIPPER_OPEN_WIDTH = 0.035  # m, gap between the fingers when open (SPEC)
FINGER_FRICTION = 1.0  # twin default: printed PLA/TPU pad on wood
# Twin default: depth of the V notch cut into each finger's inner face near its tip, which
# centres a cylindrical piece base that is off the square centre.
FINGER_NOTCH_ANGLE_DEG = 140.0  # included angle of the V (a 12 mm pawn stem still leaves a gap)
FINGER_NOTCH_HEIGHT = 0.020  # m, height of the notched pad at the fingertip

# --------------------------------------------------------------------------------------------
# Motion (SPEC, "Motion"), heights of the flange frame above the board.
# --------------------------------------------------------------------------------------------
APPROACH_HEIGHT = 0.25  # m (SPEC)
GRASP_HEIGHT = 0.095  # m (SPEC)
SLIDE_HEIGHT = 0.16  # m (SPEC)
SPEED_SCALE = 0.6  # the real robot's speed scale (SPEC / issue)
JOINT_VELOCITY_LIMITS = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)  # rad/s (SPEC)
JOINT_ACCELERATION_LIMITS = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)  # rad/s^2 (SPEC)
JOINT_JERK_LIMITS = (7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0)  # rad/s^3, Franka datasheet
CARTESIAN_VELOCITY_LIMIT = 1.7  # m/s (SPEC)

# --------------------------------------------------------------------------------------------
# Scene layout (twin defaults; the paper gives none of these)
# --------------------------------------------------------------------------------------------
# The table top fills every robot view, even jittered (so the room below it is never drawn).
TABLE_SIZE = (2.0, 1.6)  # m, table top (x, y)
TABLE_CENTRE_Y = 0.45  # m
CAPTURE_BOX_CENTRE = (0.36, 0.30)  # m, world (x, y): right of the board, as seen by the robot
CAPTURE_BOX_SIZE = (0.16, 0.20, 0.05)  # m, outer (x, y, height)
RESERVE_CENTRE = (-0.34, 0.30)  # m, world (x, y): spare pieces for promotions, left of the board
# Hover view: the camera this high above the board centre, looking straight down (whole board).
HOVER_CAMERA_HEIGHT = 0.60  # m above the board surface
# ... and shifted this far along +x (image right): the gripper's finger shows at the right edge
# of the hand camera's image, so the board is kept towards the left, clear of it.
HOVER_CAMERA_SHIFT_X = 0.05  # m
# Ready view: the camera low, on the robot's side of the board, looking at the board. Like the
# hover view it stands to the right of the board (+x), so that the board lies in the left part
# of the image, clear of the finger at its right edge (centred, the finger hid h-file pieces).
READY_CAMERA_POSITION = (0.08, 0.12, 0.50)  # m, world
READY_CAMERA_TARGET = (0.08, 0.42, 0.0)  # m, world (a little beyond the board centre)
# Side views for re-capture: the ready camera moved this far along x (left / right), still
# looking at the ready view's target; further, the finger reaches the h-file again.
SIDE_VIEW_OFFSET = 0.05  # m


@dataclass(frozen=True)
class BoardPose:
    """Pose of the board frame in the world frame.

    Attributes:
        x: Board centre x in metres.
        y: Board centre y in metres.
        yaw: Rotation about the vertical axis in radians.
        z: Height of the board's top surface in metres.
    """

    x: float = 0.0
    y: float = BOARD_NEAR_EDGE_FROM_BASE + BOARD_SIZE / 2
    yaw: float = 0.0
    z: float = BOARD_THICKNESS


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics consistent with MuJoCo's projection (square pixels, centred).

    Attributes:
        width: Image width in pixels.
        height: Image height in pixels.
        fovy_deg: Vertical field of view in degrees.
    """

    width: int = CAMERA_WIDTH
    height: int = CAMERA_HEIGHT
    fovy_deg: float = CAMERA_FOVY_DEG

    @property
    def fy(self) -> float:
        return 0.5 * self.height / math.tan(math.radians(self.fovy_deg) / 2)

    @property
    def fx(self) -> float:
        return self.fy

    @property
    def cx(self) -> float:
        return (self.width - 1) / 2

    @property
    def cy(self) -> float:
        return (self.height - 1) / 2

    @property
    def fovx_deg(self) -> float:
        return math.degrees(2 * math.atan(0.5 * self.width / self.fx))

    def matrix(self):
        """Return the 3x3 intrinsic matrix K (OpenCV convention)."""
        import numpy as np

        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])
