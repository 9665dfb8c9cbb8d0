"""The printed fingers on a Panda MjSpec, and the Franka hand's finger travel and command.

The fingers' shape (boxes in the finger frame, the V notch, the pad) is pure geometry in
:mod:`twin.core.gripper_shape`; :func:`install_printed_fingers` replaces the Menagerie finger geoms
by those boxes, and :func:`ctrl_for_gap` maps a gap between the fingers to the Menagerie gripper
actuator's command.
"""

from __future__ import annotations

import mujoco
import numpy as np

from twin import config
from twin.core.gripper_shape import finger_boxes, pad_centre_z

#: Finger joint travel of the Franka hand (m per finger); gap = 2 * q.
FINGER_TRAVEL = 0.04


def ctrl_for_gap(gap: float) -> float:
    """Return the Menagerie gripper actuator command (0-255) for a gap between the fingers (m)."""
    return float(np.clip(gap / 2 / FINGER_TRAVEL * 255.0, 0.0, 255.0))


def install_printed_fingers(spec: mujoco.MjSpec, prefix: str = "") -> None:
    """Replace the Franka finger geoms of a Panda spec by the printed fingers.

    Args:
        spec: The spec holding the (attached) Panda.
        prefix: The prefix the Panda's names carry in ``spec``.
    """
    for side in ("left_finger", "right_finger"):
        body = spec.body(prefix + side)
        for geom in list(body.geoms):
            spec.delete(geom)
        for box in finger_boxes():
            body.add_geom(
                name=f"{prefix}{side}_{box.name}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=box.half_size,
                pos=box.pos,
                quat=box.quat(),
                friction=[config.FINGER_FRICTION, 0.02, 0.002],
                rgba=[0.55, 0.56, 0.58, 1.0],  # grey PLA
                condim=4,
                solref=[0.004, 1.0],
                priority=1,
                density=1240.0,  # PLA
            )
        body.add_site(name=f"{prefix}{side}_pad", pos=[0.0, 0.0, pad_centre_z()], size=[0.002] * 3)
    for mesh_name in ("finger_0", "finger_1"):
        mesh = spec.mesh(prefix + mesh_name)
        if mesh is not None:
            spec.delete(mesh)
