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
# m, the ZED2's pixel pitch (Stereolabs' ZED 2 datasheet: 2 um x 2 um pixels; HD1080 is a crop,
# not a binning). Only the USD camera's physical lens size uses it (focal length 2.12 mm at the
# 54 deg above); every projection depends on the field of view alone.
CAMERA_PIXEL_SIZE = 2.0e-6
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
# The grasp experiment (SPEC, "Measured on the real robot", the paper's Table 3 and Fig. 12)
# --------------------------------------------------------------------------------------------
GRASP_PIECES = ("pawn", "king")  # SPEC
GRASP_SQUARES = ("a1", "a8", "h1", "h8")  # SPEC
GRASP_SHIFTS = ("centre", "halfway", "edge")  # SPEC ("halfway" defined in twin.core.grasp_shifts)
GRASP_DIRECTIONS = ("left", "right", "up", "down")  # SPEC; "up" is +y, away from the base
GRASP_TRIALS = 10  # SPEC: 10 trials per condition
GRASP_ACCURATE = 10  # SPEC: "accurate" is 10/10 successful trials
GRASP_REMEDIED = 8  # SPEC: "remedied" 8-9/10; "missed" 0-7/10; success = accurate or remedied
SYSTEM_ERROR_COMPENSATION = (0.0055, 0.010)  # m, world (x, y) added to targets (SPEC)
#: The paper's Table 3 (SPEC): fraction of conditions that were accurate or remedied.
PAPER_TABLE3 = {
    "pawn": {"centre": 1.00, "shifted": 0.65, "halfway": 0.75, "edge": 0.31, "left": 0.75,
             "right": 0.88, "up": 0.00, "down": 0.50},
    "king": {"centre": 1.00, "shifted": 0.78, "halfway": 1.00, "edge": 0.31, "left": 0.63,
             "right": 0.88, "up": 0.50, "down": 0.63},
}
#: Number of conditions behind each Table 3 column (SPEC).
PAPER_TABLE3_N = {"centre": 4, "shifted": 32, "halfway": 16, "edge": 16, "left": 8, "right": 8,
                  "up": 8, "down": 8}

# --------------------------------------------------------------------------------------------
# Engine and interaction (SPEC, "Engine and interaction"; used by twin.game)
# --------------------------------------------------------------------------------------------
ENGINE_DEPTH = 20  # SPEC: search depth of the robot's own move in the paper's game
ENGINE_THREADS_PAPER = 10  # SPEC: Stockfish 15 ran with 10 threads
#: Twin default: one thread, since this machine's 2 cores are shared with the physics.
ENGINE_THREADS = 1
ENGINE_HASH_MB = 64  # twin default (Stockfish's own default is 16 MB)
#: Twin default: depth of the evaluation after the human's move. The SPEC measured that
#: evaluation at about 1 s beside about 5 s for the depth-20 search, a fifth of it; Stockfish
#: 15.1 on one thread here needs about a fifth of its depth-20 time at depth 14 (median ratio
#: 0.17 over five middlegame positions, a third at depth 16; docs/game.md).
EVALUATION_DEPTH = 14
WIN_PROBABILITY_SLOPE = 0.00368  # SPEC: 100 / (1 + exp(-0.00368 * cp)) percent
#: SPEC gesture rule on the change of the robot's win probability (percentage points).
GESTURE_SHAKE_GAIN = 10.0  # SPEC: gain >= 10 (a human blunder) -> shake
GESTURE_LOOK_GAIN = 5.0  # SPEC: 5 <= gain < 10 -> look at the human
GESTURE_NOD_LOSS = 5.0  # SPEC: loss >= 5 (a good human move) -> nod
GESTURE_MAX_CP = 3000  # SPEC: only for non-mate scores with |cp| < 3000
#: The simulated human's imprecision (twin.game.human), twin defaults: the paper gives none. A
#: person sets a piece down by eye near its square's centre: the offset per axis is Gaussian
#: with 2 mm deviation, cut at 5 mm (a tenth of the square; Table 3's "halfway" shift is about
#: 7 mm, where the real grasp still succeeds 75-100 %); the yaw a Gaussian of 10 deg about the
#: facing direction. Now and then (one move in ten) the hand brushes a neighbour of the target
#: square and pushes it up to 3 mm, never off its square.
HUMAN_OFFSET_SIGMA = 0.002  # m, per axis, twin default
HUMAN_OFFSET_MAX = 0.005  # m, per axis, twin default
HUMAN_YAW_SIGMA_DEG = 10.0  # twin default
HUMAN_NUDGE_PROBABILITY = 0.1  # twin default
HUMAN_NUDGE_MAX = 0.003  # m, twin default
#: Simulated seconds the pieces settle after the human's hand has left (twin default).
HUMAN_SETTLE_S = 0.2
#: s: the arm held at rest in a view's pose before the hand camera's image (twin default).
CAPTURE_SETTLE_S = 0.1
#: The simulated human's strength (Stockfish's UCI_Elo; twin default: a club player, within
#: Stockfish 15.1's range of 1350-2850).
HUMAN_ELO = 1500

# --------------------------------------------------------------------------------------------
# Error model: what separates the robot's belief from the truth (twin.closedloop.error_model).
# Each source is drawn afresh for every grasp trial: a Gaussian with the mean and standard
# deviation below. The paper gives none of these; the values are twin defaults from the
# sources named, and those marked FITTED come from the documented fit to Table 3
# (docs/grasping.md, benchmarks/grasp_fit.py): with the compensation above, they reproduce the
# paper's trend (edge and "up" worst).
# --------------------------------------------------------------------------------------------
#: Hand-eye calibration, systematic translation error (m), in the camera's optical frame (x
#: right, y down, z forward). FITTED: in the hover view it moves the localized board by
#: HAND_EYE_BIAS_BOARD_PLANE (world x, y).
HAND_EYE_BIAS_BOARD_PLANE = (-0.001, -0.013)  # m, FITTED (benchmarks/results/grasp_fit.json)
#: Random part of the hand-eye translation error, per axis across the optical axis (m). FITTED.
#: (Along the optical axis the translation error is a depth error: the board-height source.)
HAND_EYE_TRANSLATION_SIGMA = 0.004  # FITTED
#: Hand-eye rotation error per axis (deg): twin default, the residual an eye-in-hand calibration
#: with a printed target typically leaves (tenths of a degree).
HAND_EYE_ROTATION_SIGMA_DEG = 0.1
#: Camera intrinsics error: relative focal-length error and principal-point error (px), twin
#: defaults for a factory-calibrated stereo camera (the ZED2 ships calibrated).
FOCAL_LENGTH_SIGMA = 0.001
PRINCIPAL_POINT_SIGMA_PX = 2.0
#: Board-height error (m): the table's and markers' height as believed; twin default. The
#: fingertips clear the board by about 3 mm at the grasp, so every error in height counts: a
#: focal-length error of 0.1 % alone misjudges the board's height by 0.6 mm from the hover view.
BOARD_HEIGHT_SIGMA = 0.0005
#: Arm positioning error per axis (m): the Panda's absolute accuracy at the board. Franka gives
#: its repeatability (+-0.1 mm), not its absolute accuracy; half a millimetre is the twin default.
ARM_POSITION_SIGMA = 0.0005
#: Image noise of the hover captures: Gaussian sensor noise (8-bit gray levels), twin default.
IMAGE_NOISE_LEVELS = 2.0
#: Depth noise of the hand camera's look for re-centring (relative to depth), twin default (the
#: ZED2's depth error grows with distance; about 1 % at short range).
DEPTH_NOISE_RELATIVE = 0.01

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
