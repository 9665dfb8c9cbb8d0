"""Tests of twin.robot.sim_setup: gravity compensation and the force-limited grasp, on a copy."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from twin.core import motion_config
from twin.robot.sim_setup import gripper_actuator_name, prepare_scene
from twin.scenes.builder import PANDA_PREFIX


@pytest.fixture(scope="module")
def prepared(start_scene):
    return prepare_scene(start_scene)


def test_every_panda_body_is_gravity_compensated(prepared, start_scene) -> None:
    m = prepared.model
    panda = [b for b in range(m.nbody) if m.body(b).name.startswith(PANDA_PREFIX)]
    assert panda and all(m.body_gravcomp[b] == 1.0 for b in panda)
    others = [b for b in range(m.nbody) if b and not m.body(b).name.startswith(PANDA_PREFIX)]
    assert all(m.body_gravcomp[b] == 0.0 for b in others)
    # The scene it came from keeps the Menagerie model as it is.
    assert not all(start_scene.model.body_gravcomp[b] == 1.0 for b in panda)


def test_the_grasp_force_is_limited(prepared, start_scene) -> None:
    act = prepared.model.actuator(gripper_actuator_name())
    force = 2.0 * motion_config.GRASP_FORCE  # the tendon splits it between the two fingers
    assert act.forcelimited[0] == 1
    assert np.allclose(act.forcerange, [-force, force])
    assert act.biasprm[1] == pytest.approx(-motion_config.GRIPPER_STIFFNESS)
    assert act.biasprm[2] == pytest.approx(-force / motion_config.GRIPPER_SPEED)
    original = start_scene.model.actuator(gripper_actuator_name())
    assert not np.allclose(original.biasprm[:3], act.biasprm[:3])


def test_the_state_carries_over_and_nothing_is_shared(start_scene) -> None:
    prepared = prepare_scene(start_scene)
    assert prepared.model is not start_scene.model and prepared.data is not start_scene.data
    assert np.array_equal(prepared.data.qpos, start_scene.data.qpos)
    assert np.array_equal(prepared.data.ctrl, start_scene.data.ctrl)
    assert prepared.data.time == start_scene.data.time
    assert prepared.placements == start_scene.placements
    before = start_scene.data.qpos.copy()
    mujoco.mj_step(prepared.model, prepared.data)  # stepping the copy leaves the scene alone
    assert prepared.data.time > start_scene.data.time
    assert np.array_equal(start_scene.data.qpos, before)
