"""A scripted policy solves the grasp task from the observations alone (see ``scripted.py``).

The robot's belief is its own hover localization through the fitted error model: the policy
sees only the believed board pose, its own TCP and the known geometry, never the simulator.
"""

import numpy as np
import pytest

import twin.envs
from twin.envs.task import SUCCESS_REWARD

from scripted import ScriptedGrasp


@pytest.fixture(scope="module")
def grasp_env():
    env = twin.envs.make("grasp", seed=0, images=False)
    yield env
    env.close()


def test_the_scripted_policy_grasps_and_lifts_the_pawn(grasp_env):
    step = grasp_env.reset()
    truth = grasp_env.task.rig.scene.config.board_pose
    belief = step.observation["believed_board_pose"]
    assert np.abs(belief[:2] - [truth.x, truth.y]).max() > 1e-4  # a belief, not the truth
    policy, rewards = ScriptedGrasp(), []
    while not step.last():
        step = grasp_env.step(policy(step.observation))
        rewards.append(step.reward)
    assert policy.phase == "lift"
    assert step.discount == 0.0 and rewards[-1] == SUCCESS_REWARD  # terminated by success
    assert len(rewards) < grasp_env.task.step_limit
    assert grasp_env.task.scoring.lifted()


def test_doing_nothing_earns_nothing_and_is_truncated():
    env = twin.envs.make("grasp", seed=0, images=False, belief="truth", step_limit=4)
    try:
        step = env.reset()
        rewards = []
        while not step.last():
            step = env.step(np.array([0.0, 0.0, 0.0, 0.0, 1.0]))
            rewards.append(step.reward)
        assert rewards == [0.0] * 4 and step.discount == 1.0
    finally:
        env.close()
