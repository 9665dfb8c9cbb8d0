"""The Gymnasium wrapper passes Gymnasium's own environment checker, with the spaces the dm_env
specs give."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from twin.envs.gym import GymEnv  # noqa: E402


@pytest.fixture(scope="module")
def gym_env():
    env = GymEnv("grasp", seed=0, render_mode="rgb_array", image_size=(16, 16),
                 belief="truth", step_limit=5)
    yield env
    env.close()


def test_gymnasium_checker_passes(gym_env):
    check_env(gym_env, skip_close_check=True)


def test_spaces_follow_the_specs(gym_env):
    obs_space, act_space = gym_env.observation_space, gym_env.action_space
    assert obs_space["hand_image"].dtype == np.uint8 and obs_space["hand_image"].shape == (16, 16, 3)
    assert obs_space["believed_board_pose"].shape == (4,)
    assert act_space.shape == (5,) and act_space.high[4] == 1.0 and act_space.low[4] == 0.0


def test_the_step_limit_is_a_truncation(gym_env):
    gym_env.reset(seed=1)
    ends = [gym_env.step(np.array([0, 0, 0, 0, 1.0]))[2:4] for _ in range(5)]
    assert ends[:4] == [(False, False)] * 4 and ends[4] == (False, True)


def test_registered_ids_make_the_tasks():
    env = gymnasium.make("ChessTwin/Grasp-v0", images=False, belief="truth", seed=0)
    try:
        obs, _ = env.reset(seed=0)
        assert "hand_image" not in obs and env.unwrapped.env.task.name == "grasp"
    finally:
        env.close()
