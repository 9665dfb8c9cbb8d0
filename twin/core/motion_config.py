"""How the twin's arm moves pieces: heights, orientation, gripper and tolerances, with sources.

The real robot (SPEC "Motion" and its public code, ``move_chess_panda/scripts``) plans in the
Franka *flange* frame (``panda_link8``), in its own board frame:

* it approaches ``APPROACH_HEIGHT`` = 0.25 m above the board (``Z_ABOVE_BOARD``);
* it descends by ``GRASP_HEIGHT`` = 0.095 m to grasp (``Z_TO_PIECE`` is a descent, subtracted
  from the approach height), so the flange grasps 0.155 m above the board;
* it slides (and sets a hopped piece down) at ``SLIDE_HEIGHT`` = 0.16 m: the grasp height plus a
  small lift (``Z_DROP`` = 4 mm in the code; the SPEC's 0.16 m rounds 0.159 m), so the piece is
  carried just clear of the board and released from there;
* it hops (and carries a captured piece to the box) at the approach height;
* it grasps with 10 N (``GraspGoal(force=10)``) and opens to 35 mm.

These heights do not transfer to the twin one-to-one: the twin's fingers grip each piece's
cylindrical grip band (:func:`twin.core.piece_shapes.grip_band`), whose height depends on the
piece, and its TCP (the ``panda/tcp`` site, between the finger pads' centres) is 0.128 m below the
flange, 0.235 m below ``link7``. The twin therefore defines *TCP heights above the surface the
piece stands on* (the board top, or the table for reserve pieces):

* **grasp**: the pad's centre at the middle of the grip band, raised where needed so that the
  pad's lower edge clears the piece's base disk (the collision primitive under the band) by
  :data:`BASE_DISK_CLEARANCE`; see :func:`twin.core.grasp_geometry.grasp_height`;
* **approach / hop / carry**: the grasp height plus :data:`APPROACH_CLEARANCE` (the real robot's
  0.095 m descent): the carried piece's base clears the board by 95 mm, 17 mm above a king;
* **slide**: the grasp height plus :data:`SLIDE_LIFT` (the real robot's slide lift);
* **release**: the grasp height plus :data:`RELEASE_LIFT`, where the piece is set down and the
  fingers open (the real robot opens at the slide height).

The hand points straight down, the fingers closing along one of the board's diagonals
(:data:`HAND_YAW` plus a multiple of 90 deg; the fingers are alike, so all four grip the same and
the planner picks the one the arm reaches best, :mod:`twin.robot.arm_planner`). The real robot
closes them along the ranks, but it grasps about 11 mm higher on the piece; at the twin's grasp
height the open fingertips come down beside the neighbouring pieces' base disks, and along a
diagonal even a king's base on an orthogonally adjacent square stays 2.9 mm clear of the open
fingers (:mod:`twin.core.grasp_geometry`), where along a rank it would overlap by 8.5 mm.
"""

from __future__ import annotations

import math

from twin import config

# --------------------------------------------------------------------------------------------
# The real robot's motion (flange frame, its board frame), for reference and derivation.
# --------------------------------------------------------------------------------------------
REAL_GRASP_FLANGE_HEIGHT = config.APPROACH_HEIGHT - config.GRASP_HEIGHT
"""0.155 m: the real flange's height above the board when it grasps (approach less descent)."""
REAL_SLIDE_LIFT_CODE = 0.004
"""m, ``Z_DROP`` in the real robot's code: how far above the grasp height it slides and places."""

# --------------------------------------------------------------------------------------------
# Heights of the twin's TCP above the surface a piece stands on.
# --------------------------------------------------------------------------------------------
APPROACH_CLEARANCE = config.GRASP_HEIGHT
"""m (0.095): approach / hop / carry height above the grasp height (the real descent)."""
SLIDE_LIFT = config.SLIDE_HEIGHT - REAL_GRASP_FLANGE_HEIGHT
"""m (0.005): slide / place height above the grasp height (SPEC: 0.16 - 0.155)."""
RELEASE_LIFT = 0.001
"""m, twin default: the fingers open with the piece this far above the surface. The real robot
releases at the slide height, dropping the piece 4 mm; the twin's light pieces, squeezed with
10 N on soft contacts, can jump by a centimetre when let go in mid-air, so the twin sets the piece
down (a short vertical line) before it opens."""
PAD_HALF_HEIGHT = config.FINGER_NOTCH_HEIGHT / 2
"""m (0.010): half the height of the notched pad; the TCP is at the pad's centre."""
BASE_DISK_CLEARANCE = 0.002
"""m, twin default: the pad's lower edge stays this far above a grasped piece's base disk."""

# --------------------------------------------------------------------------------------------
# Hand orientation.
# --------------------------------------------------------------------------------------------
HAND_YAW = math.radians(45.0)
"""rad, twin default: a direction (from the world's +x) along which the fingers close; the
planner also uses it turned by multiples of 90 deg (the board's other diagonal, both senses)."""

REAL_HAND_YAWS = (0.0, math.pi)
"""rad: the real robot's hand yaws, the fingers closing along the ranks (the board's x). The grasp
benchmark uses them, as the paper's experiment did: with no neighbouring pieces, the open
fingers have room along the rank, and the fingers' long capture range lies along x."""

# --------------------------------------------------------------------------------------------
# Gripper.
# --------------------------------------------------------------------------------------------
GRASP_FORCE = 10.0
"""N, the real robot's grasp force (``GOALFORCE``): each finger presses the piece with it."""
GRIPPER_SPEED = 0.1
"""m/s, twin default: finger speed while opening or closing (Franka Hand: up to 0.1 m/s)."""
GRIPPER_STIFFNESS = 10000.0
"""N/m on the gripper's tendon, twin default: stiff enough that closing on any piece saturates
the force limit (the fingers stop 2.4 mm or more short of closed)."""
GRIPPER_SETTLE_SPEED = 0.002
"""m/s: the fingers count as stopped below this speed."""
GRIPPER_TIMEOUT = 0.8
"""s: longest wait for the fingers to stop after a gripper command."""
RELEASE_CLEARANCE = 0.003
"""m, twin default: where a piece is set down, the lift starts once each finger has opened
this far from it (the fingers go on opening meanwhile): waiting for them to stop at the full
opening took some 0.1 s a release, the piece long let go. A piece dropped into the capture box
falls between the fingers: there they open fully first."""
GRASP_GAP_TOLERANCE = 0.0015
"""m: a grasp fails when a finger stands this much closer than the piece's expected opening."""

# --------------------------------------------------------------------------------------------
# Trajectories and IK.
# --------------------------------------------------------------------------------------------
LINE_SAMPLE_SPACING = 0.004
"""m: Cartesian lines are solved by IK at least this densely."""
LINE_TOLERANCE = 0.002
"""m: largest allowed distance of the planned TCP from its straight line."""
LIMIT_MARGIN = 0.98
"""Fraction of each (scaled) joint limit that trajectories use, for numerical headroom."""
NOMINAL_ARM_QPOS = (0.0, -0.785398, 0.0, -2.356194, 0.0, 1.570796, 0.785398)
"""rad: the Panda's classic hand-down "ready" posture, the IK posture and first seed."""
POSTURE_COST = 1e-2
"""Weight of the posture task in the IK (keeps one elbow branch over the whole board)."""
WAYPOINT_SETTLE = 0.0
"""s, twin default: the shortest rest at a waypoint where the arm stops. 0: the arm goes on as
soon as it is there and at rest (:data:`SETTLE_TOLERANCE`, :data:`SETTLE_SPEED`); with the
servos' feed-forward it ends its trajectories within 1 mrad of them, slower than 0.006 rad/s,
so a fixed rest (20 ms at each of some eight stops a move, before) only added time."""
SETTLE_TOLERANCE = 0.002
"""rad: at a waypoint the arm waits until every joint is this close to it (TCP within ~1 mm)."""
SETTLE_SPEED = 0.01
"""rad/s: ... and until every joint is slower than this (at rest)."""
SETTLE_TIMEOUT = 0.3
"""s: longest wait at a waypoint."""

# --------------------------------------------------------------------------------------------
# Verification of a move from the simulator's truth.
# --------------------------------------------------------------------------------------------
PLACE_TOLERANCE = 0.010
"""m: a moved piece's axis must end within this distance (per axis) of its square's centre."""
DISPLACEMENT_TOLERANCE = 0.003
"""m: a piece the move does not handle must not move further than this."""
UPRIGHT_TOLERANCE_DEG = 10.0
"""deg: largest tilt of a piece's axis from vertical that counts as upright."""
FLYING_SPEED = 3.0
"""m/s: a piece faster than this is flying (a physics blow-up)."""
