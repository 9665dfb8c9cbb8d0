"""The same seed gives the same episodes; another seed gives others.

Everything random in an episode (the piece's yaw, the error draw, the localization's sensor
noise, the arm's positioning error) comes from the seed: two environments made with one seed
observe and earn the same under a fixed action sequence, images included.
"""

import numpy as np

import twin.envs

ACTIONS = [np.array([0.01, -0.005, -0.02, 0.05, 1.0])] * 3 + [np.array([0, 0, 0, 0, 0.0])] * 2


def _episode(env):
    steps = [env.reset()] + [env.step(a) for a in ACTIONS]
    return [s.observation for s in steps], [s.reward for s in steps[1:]]


def _same(a, b) -> bool:
    return all(np.array_equal(x[k], y[k]) for x, y in zip(a, b) for k in x)


def test_one_seed_one_episode_another_seed_another():
    make = lambda seed: twin.envs.make("grasp", seed=seed, image_size=(16, 16))  # noqa: E731
    first, again = make(7), make(7)
    try:
        obs_a, rewards_a = _episode(first)
        obs_b, rewards_b = _episode(again)
        assert _same(obs_a, obs_b) and rewards_a == rewards_b
        first.task.reseed(8)
        obs_c, _ = _episode(first)
        assert not np.array_equal(obs_a[0]["believed_board_pose"], obs_c[0]["believed_board_pose"])
        assert not np.array_equal(obs_a[0]["hand_image"], obs_c[0]["hand_image"])  # piece's yaw
    finally:
        first.close()
        again.close()
