"""Both tasks in both action modes keep dm_env's contract (dm_env's own test mixin).

The mixin steps each environment through resets, fresh-environment steps and a long action
sequence that reaches the step limit (a truncated ``LAST``), checking every observation, reward
and discount against the specs. Small images or none and the oracle belief keep it fast.
"""

import numpy as np
import pytest
from absl.testing import absltest
from dm_env import StepType, test_utils

import dm_env
import twin.envs

_ENVS: dict[tuple, dm_env.Environment] = {}
OPTIONS = dict(seed=3, image_size=(12, 16), belief="truth", step_limit=6)


def _env(task: str, action: str, images: bool, fresh: bool = False) -> dm_env.Environment:
    """One environment per combination for the module (a closed one renders again), or a new
    one where the test needs a fresh environment."""
    key = (task, action, images)
    if fresh:
        return twin.envs.make(task, action=action, images=images, **OPTIONS)
    if key not in _ENVS:
        _ENVS[key] = twin.envs.make(task, action=action, images=images, **OPTIONS)
    return _ENVS[key]


class _Contract(test_utils.EnvironmentTestMixin):
    task, action, images = "grasp", "joint", True

    def make_object_under_test(self):
        fresh = self._testMethodName == "test_step_on_fresh_environment"
        return _env(self.task, self.action, self.images, fresh)

    def make_action_sequence(self):
        """Small actions about where the arm stands, past the step limit (6): LAST, then FIRST."""
        spec = self.environment.action_spec()
        rng = np.random.default_rng(1)
        for _ in range(8):
            if self.action == "joint":
                q = self.environment.task.rig.executor.arm_q()
                yield np.clip(np.append(q + rng.normal(0, 0.02, 7), 1.0), spec.minimum,
                              spec.maximum)
            else:
                yield rng.uniform(spec.minimum, spec.maximum) * 0.5


class GraspJointContract(_Contract, absltest.TestCase):
    task, action, images = "grasp", "joint", True


class MoveEndEffectorContract(_Contract, absltest.TestCase):
    task, action, images = "move", "ee_delta", False


@pytest.mark.parametrize("task, action", [("grasp", "ee_delta"), ("move", "joint")])
def test_the_other_combinations_match_their_specs(task, action):
    env = _env(task, action, task == "grasp")
    obs_spec, act_spec = env.observation_spec(), env.action_spec()
    assert act_spec.shape == ((5,) if action == "ee_delta" else (8,))
    step = env.reset()
    assert step.step_type is StepType.FIRST
    for name, spec in obs_spec.items():
        spec.validate(step.observation[name])
    rng = np.random.default_rng(0)
    for _ in range(6):  # the step limit: the last step is a truncation
        if action == "joint":  # a small move about where the arm stands
            value = np.append(env.task.rig.executor.arm_q() + rng.normal(0, 0.02, 7), 0.5)
        else:
            value = rng.uniform(act_spec.minimum, act_spec.maximum)
        act_spec.validate(value)
        step = env.step(value)
        assert set(step.observation) == set(obs_spec)
        for name, spec in obs_spec.items():
            spec.validate(step.observation[name])
    assert step.last() and step.discount == 1.0


def test_images_have_the_asked_size_and_show_the_scene():
    env = _env("grasp", "joint", True)
    image = env.reset().observation["hand_image"]
    assert image.shape == (12, 16, 3) and image.dtype == np.uint8
    assert image.std() > 1.0  # not a blank frame


def test_a_joint_target_is_approached_at_the_velocity_limit():
    env = _env("grasp", "joint", True)
    q0 = env.reset().observation["joint_positions"]
    goal = q0.copy()
    goal[0] += 1.0  # far more than one action may move
    q1 = env.step(np.append(goal, 1.0)).observation["joint_positions"]
    moved = q1[0] - q0[0]
    assert 0.01 < moved < 0.2  # towards the goal, no jump (2.175 rad/s x 0.04 s = 0.087 rad)


def test_an_ee_delta_moves_the_believed_tcp_by_the_delta():
    env = _env("grasp", "ee_delta", True)
    tcp0 = env.reset().observation["tcp_pose"]
    env.step(np.array([0.0, 0.0, -0.02, 0.0, 1.0]))
    for _ in range(5):  # hold (to the step limit): the arm settles on the target
        step = env.step(np.array([0.0, 0.0, 0.0, 0.0, 1.0]))
    tcp = step.observation["tcp_pose"]
    np.testing.assert_allclose(tcp[2] - tcp0[2], -0.02, atol=0.002)
    np.testing.assert_allclose(tcp[:2], tcp0[:2], atol=0.004)
