"""The move task's rewards and ends, from the truth: placed, disturbed, knocked over.

The pieces are put where each case needs them by setting the physics state directly (the
scoring is what is tested, not a policy).
"""

import chess
import mujoco
import numpy as np
import pytest

import twin.envs
from twin import board_geometry
from twin.core.transforms import quat_z
from twin.envs.task import DISTURB_PENALTY, FAIL_REWARD, SUCCESS_REWARD


@pytest.fixture(scope="module")
def move_env():
    env = twin.envs.make("move", seed=0, images=False, belief="truth")
    yield env
    env.close()


def _qpos_adr(env, name):
    scene = env.task.rig.scene
    return int(scene.model.jnt_qposadr[scene.model.body(scene.piece_body(name)).jntadr[0]])


def _hold(env):
    return env.step(np.array([0.0, 0.0, 0.0, 0.0, 1.0]))


def test_the_default_move_is_e7_to_e5_among_the_start_position(move_env):
    task = move_env.task
    assert (task.source, task.target) == (chess.E7, chess.E5)
    assert len(task.scoring.others) == 31


def test_a_disturbed_piece_costs_once(move_env):
    move_env.reset()
    adr = _qpos_adr(move_env, "pd7")
    data = move_env.task.rig.scene.data
    data.qpos[adr] += 0.01  # the d7 pawn pushed 1 cm along x
    mujoco.mj_forward(move_env.task.rig.scene.model, data)
    first, second = _hold(move_env), _hold(move_env)
    assert first.reward == pytest.approx(-DISTURB_PENALTY) and not first.last()
    assert second.reward == 0.0


def test_a_piece_knocked_over_ends_the_episode(move_env):
    move_env.reset()
    adr = _qpos_adr(move_env, "pf7")
    data = move_env.task.rig.scene.data
    data.qpos[adr + 2] += 0.01
    data.qpos[adr + 3:adr + 7] = [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0]  # on its side
    step = _hold(move_env)
    assert step.last() and step.discount == 0.0 and step.reward == FAIL_REWARD


def test_the_piece_standing_on_the_target_succeeds(move_env):
    move_env.reset()
    task = move_env.task
    scene = task.rig.scene
    adr = _qpos_adr(move_env, task.piece)
    xy = board_geometry.square_centre_world(task.target, scene.config.board_pose)[:2]
    scene.data.qpos[adr:adr + 2] = xy + [0.002, -0.003]  # within the 10 mm tolerance
    scene.data.qpos[adr + 3:adr + 7] = quat_z(0.3)
    mujoco.mj_forward(scene.model, scene.data)
    step = _hold(move_env)
    while not step.last():  # it settles onto the board within a few actions
        step = _hold(move_env)
    assert step.discount == 0.0 and step.reward == SUCCESS_REWARD
