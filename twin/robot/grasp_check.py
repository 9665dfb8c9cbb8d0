"""Did the fingers get the piece? Grasp and hold checks from finger positions and contacts.

A grasp succeeds when, after the force-limited close, both fingers touch the piece and stand
where a piece of that type stops them: no closer than the V notch's opening on the piece's grip
band less :data:`~twin.core.motion_config.GRASP_GAP_TOLERANCE` (closed further: nothing, or too
little, between them) and no wider than the opening on its widest part at the pad's height plus
:data:`BLOCKED_TOLERANCE` (stopped early: on something else). Wider than that, the fingers hold
the piece all the same when both touch it, neither touches anything else and the gap is no
wider than the piece at its widest (the belief's height or a tilt put the pads on a wider part
of it); anything else stopped them (blocked). Before the fingers let it go, a carried piece must
still be in the hand (:func:`still_held`).
"""

from __future__ import annotations

from dataclasses import dataclass

import chess
import mujoco
import numpy as np

from twin import config
from twin.core import grasp_geometry, motion_config
from twin.scenes.builder import PANDA_PREFIX, piece_body_name

#: m: how much wider than expected the fingers may stop on a piece.
BLOCKED_TOLERANCE = 0.003
#: m: how far a carried piece may hang from where it was grasped and still count as held.
HOLD_TOLERANCE = 0.008


@dataclass(frozen=True)
class GraspOutcome:
    """The result of closing the gripper on a piece.

    Attributes:
        piece: Placement name of the piece.
        success: Whether the piece is held.
        opening: Finger joint position where the fingers stopped (m).
        expected_min: Smallest acceptable opening (m).
        expected_max: Largest acceptable opening (m).
        left_contact: Whether the left finger touches the piece.
        right_contact: Whether the right finger touches the piece.
        reason: Why it failed (empty on success).
    """

    piece: str
    success: bool
    opening: float
    expected_min: float
    expected_max: float
    left_contact: bool
    right_contact: bool
    reason: str = ""

    @property
    def finger_gap(self) -> float:
        """The gap between the fingers' inner faces where they stopped (m): twice ``opening``."""
        return 2.0 * self.opening

    def to_dict(self) -> dict:
        """Return a JSON-ready dict (lengths in mm).

        The fingers' position is reported as the *finger gap*, the distance between their inner
        faces (twice the finger joint position ``opening``), as in ``twin move``'s text and in
        the failure reasons: ``finger_gap_mm`` and the acceptable ``expected_finger_gap_mm``.
        """
        return {
            "piece": self.piece,
            "success": self.success,
            "finger_gap_mm": round(self.opening * 2000, 2),
            "expected_finger_gap_mm": [round(self.expected_min * 2000, 2),
                                       round(self.expected_max * 2000, 2)],
            "contacts": {"left": self.left_contact, "right": self.right_contact},
            "reason": self.reason,
        }


def _finger_touches(model: mujoco.MjModel, data: mujoco.MjData) -> dict[int, set[int]]:
    """Return finger body id -> the ids of the bodies it touches now (both fingers)."""
    touches = {model.body(PANDA_PREFIX + side).id: set()
               for side in ("left_finger", "right_finger")}
    for c in data.contact[: data.ncon]:
        b1, b2 = int(model.geom_bodyid[c.geom1]), int(model.geom_bodyid[c.geom2])
        if b1 in touches:
            touches[b1].add(b2)
        if b2 in touches:
            touches[b2].add(b1)
    return touches


def finger_contacts(model: mujoco.MjModel, data: mujoco.MjData, piece: str) -> tuple[bool, bool]:
    """Return whether the (left, right) finger touches a piece's collision geoms."""
    body = model.body(piece_body_name(piece)).id
    left, right = _finger_touches(model, data).values()
    return body in left, body in right


def touches_other(model: mujoco.MjModel, data: mujoco.MjData, piece: str) -> bool:
    """Return whether a finger touches anything but the piece (another piece, the board)."""
    touches = _finger_touches(model, data)
    allowed = set(touches) | {model.body(piece_body_name(piece)).id,
                              model.body(PANDA_PREFIX + "hand").id}
    return any(touched - allowed for touched in touches.values())


def widest_opening(piece_type: chess.PieceType) -> float:
    """The finger joint position on a piece at its widest (its base's diameter), m."""
    return grasp_geometry.finger_opening(config.PIECE_DIMENSIONS[piece_type][1] / 2)


def assess_grasp(model: mujoco.MjModel, data: mujoco.MjData, piece: str,
                 piece_type: chess.PieceType, opening: float) -> GraspOutcome:
    """Judge a grasp from the fingers' opening and contacts.

    Args:
        model: The scene's model.
        data: Its data, after the close.
        piece: Placement name of the piece meant to be grasped.
        piece_type: Its type.
        opening: Mean finger joint position after the close (m).
    """
    lo = grasp_geometry.stem_opening(piece_type) - motion_config.GRASP_GAP_TOLERANCE
    hi = grasp_geometry.expected_opening(piece_type) + BLOCKED_TOLERANCE
    left, right = finger_contacts(model, data, piece)
    if opening < lo:
        reason = (f"the fingers closed to {opening * 2000:.1f} mm, narrower than the "
                  f"{chess.piece_name(piece_type)} allows: nothing between them")
    elif opening > hi and not (left and right and opening <= widest_opening(piece_type)
                               and not touches_other(model, data, piece)):
        reason = f"the fingers stopped at {opening * 2000:.1f} mm, wider than the piece: blocked"
    elif not (left and right):
        reason = "the fingers do not both touch the piece"
    else:
        reason = ""
    return GraspOutcome(piece, not reason, opening, lo, hi, left, right, reason)


def still_held(model: mujoco.MjModel, data: mujoco.MjData, piece: str,
               piece_type: chess.PieceType) -> bool:
    """Return whether a carried piece is still in the hand.

    It is when a finger touches it and it hangs where it was grasped: its axis within
    :data:`HOLD_TOLERANCE` of the TCP's, its base the grasp height below the TCP (within the
    same tolerance). (While carried, the V notch of one finger may hold it with the other
    finger's contact coming and going, so one touching finger is enough.)
    """
    left, right = finger_contacts(model, data, piece)
    tcp = data.site(PANDA_PREFIX + "tcp").xpos
    base = data.body(piece_body_name(piece)).xpos
    offset = tcp - base
    drop = offset[2] - grasp_geometry.grasp_height(piece_type)
    return ((left or right) and float(np.hypot(offset[0], offset[1])) < HOLD_TOLERANCE
            and abs(float(drop)) < HOLD_TOLERANCE)
