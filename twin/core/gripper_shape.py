"""The shape of the 3D-printed fingers that replace the Franka fingers: pure boxes, no MuJoCo.

Each finger is the SPEC's 25 x 79.7 x 21 mm block on the Franka finger carriage. Near its tip
the inner face carries a V notch (a pad of two faces meeting at
:data:`twin.config.FINGER_NOTCH_ANGLE_DEG`): closing on a cylindrical piece base that sits off
the square centre, the faces push it to the notch's apex, so the piece ends up centred between the
fingers along both axes. Above the pad the inner face is set back, so that the wider upper part of
a piece does not touch the finger.

The geometry is boxes in the finger frame; :func:`twin.assets.gripper.install_printed_fingers`
applies it to a Panda MjSpec. The finger frame is the Menagerie ``left_finger``/``right_finger``
body frame: z along the hand axis (towards the tip), y pointing away from the other finger (the
finger's inner face is at y = 0 when the gripper is closed), x across the finger.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from twin import config
from twin.core.transforms import quat_z

#: Set-back of the inner face above the pad (m), beyond the notch's depth.
UPPER_SETBACK = 0.004
#: Thickness of each notch face's plate (m).
NOTCH_PLATE = 0.004
#: Where the finger sits on the Menagerie carriage: its top at the finger body origin.
FINGER_TOP_Z = 0.0


@dataclass(frozen=True)
class Box:
    """A box in the finger frame.

    Attributes:
        name: Suffix of the geom name.
        half_size: Half extents (x, y, z) in metres.
        pos: Centre in metres.
        yaw: Rotation about z in radians.
    """

    name: str
    half_size: tuple[float, float, float]
    pos: tuple[float, float, float]
    yaw: float = 0.0

    def quat(self) -> tuple[float, float, float, float]:
        """Return the rotation as a MuJoCo (w, x, y, z) quaternion."""
        return tuple(float(v) for v in quat_z(self.yaw))


def notch_depth() -> float:
    """Return how deep the V notch cuts into the finger's inner face at its apex (m)."""
    width = config.FINGER_SIZE[0]
    half_angle = math.radians(config.FINGER_NOTCH_ANGLE_DEG) / 2
    return (width / 2) / math.tan(half_angle)


def tip_z() -> float:
    """Return the z of the fingertip in the finger frame (m)."""
    return FINGER_TOP_Z + config.FINGER_SIZE[1]


def pad_centre_z() -> float:
    """Return the z of the notched pad's centre: the grasp point along the hand axis (m)."""
    return tip_z() - config.FINGER_NOTCH_HEIGHT / 2


def finger_boxes() -> list[Box]:
    """Return the collision boxes of one printed finger, in the finger frame."""
    width, length, depth = config.FINGER_SIZE
    pad_h = config.FINGER_NOTCH_HEIGHT
    d = notch_depth()
    upper_front = d + UPPER_SETBACK
    upper_len = length - pad_h
    boxes = [
        Box(
            "upper",
            (width / 2, (depth - upper_front) / 2, upper_len / 2),
            (0.0, (depth + upper_front) / 2, FINGER_TOP_Z + upper_len / 2),
        ),
        Box(
            "pad_back",
            (width / 2, (depth - d) / 2, pad_h / 2),
            (0.0, (depth + d) / 2, pad_centre_z()),
        ),
    ]
    face_len = math.hypot(width / 2, d)
    for side, sign in (("pad_left", -1.0), ("pad_right", 1.0)):
        # The face runs from (sign * w/2, 0) on the inner face to the apex (0, d); the finger's
        # material lies behind it (+y), its normal points into the free space (-y).
        mid = np.array([sign * width / 4, d / 2])
        direction = np.array([-sign * width / 2, d]) / face_len
        normal = np.array([-sign * d, -width / 2]) / face_len
        centre = mid - normal * NOTCH_PLATE / 2
        yaw = math.atan2(direction[1], direction[0])
        boxes.append(
            Box(
                side,
                (face_len / 2, NOTCH_PLATE / 2, pad_h / 2),
                (float(centre[0]), float(centre[1]), pad_centre_z()),
                yaw,
            )
        )
    return boxes
