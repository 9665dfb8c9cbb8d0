"""The two changes the motion makes to a scene's robot, applied to a copy of its spec.

The scene (:mod:`twin.scenes.builder`) keeps the Menagerie Panda as it is. To move pieces like the
real robot, the twin's arm needs two things the Menagerie model does not have; they belong in
:func:`twin.assets.robot.panda_spec` and are applied here until they move there:

1. **Gravity compensation** of the arm (``gravcomp = 1`` on every Panda body), as the Franka
   controller compensates gravity itself. Without it the position servos sag under the arm's
   weight by several millimetres at the TCP, more than the fingertips' clearance above the board.
2. **A force-limited grasp** (the Franka Hand's ``grasp`` action, SPEC and the real robot's
   ``GraspGoal(force=10)``): the Menagerie gripper is a 100 N/m position servo on the fingers'
   tendon, which squeezes a piece with well under 1 N. It becomes a stiff servo
   (:data:`~twin.core.motion_config.GRIPPER_STIFFNESS`) whose force is limited to twice
   :data:`~twin.core.motion_config.GRASP_FORCE` (the tendon splits its force evenly between the
   fingers, so each presses with ``GRASP_FORCE``), with damping that caps the finger speed at
   :data:`~twin.core.motion_config.GRIPPER_SPEED`. Commanded closed (gap 0) on a piece, the
   force saturates: the fingers hold the piece with the force limit.

The spec is copied and recompiled (under 0.1 s); the state of the scene's data carries over.
"""

from __future__ import annotations

import dataclasses

import mujoco

from twin.assets import gripper, robot
from twin.core import motion_config
from twin.scenes.builder import PANDA_PREFIX, TwinScene

#: Attribute set on a prepared scene's model so that preparing twice is harmless.
_MARK = "twin_motion_ready"


def gripper_actuator_name() -> str:
    """Return the scene's name of the gripper actuator."""
    return PANDA_PREFIX + robot.GRIPPER_ACTUATOR


def configure_spec(spec: mujoco.MjSpec) -> None:
    """Apply the motion's changes to a scene spec in place (see the module docstring)."""
    for body in spec.bodies:
        if body.name.startswith(PANDA_PREFIX):
            body.gravcomp = 1.0
    actuator = spec.actuator(gripper_actuator_name())
    stiffness = motion_config.GRIPPER_STIFFNESS
    force = 2.0 * motion_config.GRASP_FORCE
    damping = force / motion_config.GRIPPER_SPEED
    gain = list(actuator.gainprm)
    gain[0] = stiffness * gripper.FINGER_TRAVEL / 255.0  # finger travel over the 0-255 command
    actuator.gainprm = gain
    bias = list(actuator.biasprm)
    bias[0], bias[1], bias[2] = 0.0, -stiffness, -damping
    actuator.biasprm = bias
    actuator.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    actuator.forcerange = [-force, force]


def prepare_scene(scene: TwinScene) -> TwinScene:
    """Return a scene whose robot can move pieces: the same world, recompiled with the changes.

    The given scene is not changed; the returned one shares nothing mutable with it. Its data
    holds the given scene's state (positions, velocities, controls, time).

    Args:
        scene: A scene from :func:`twin.scenes.builder.build_scene`.
    """
    spec = scene.spec.copy()
    configure_spec(spec)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = scene.data.qpos
    data.qvel[:] = scene.data.qvel
    data.ctrl[:] = scene.data.ctrl
    data.time = scene.data.time
    mujoco.mj_forward(model, data)
    return dataclasses.replace(scene, spec=spec, model=model, data=data)
