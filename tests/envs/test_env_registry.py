"""``twin.envs.make``: the contract's names, and bad names or options as one EnvError line."""

import dm_env
import pytest

import twin.envs
from twin.envs.errors import EnvError
from twin.errors import TwinError


def test_both_contract_tasks_are_registered():
    assert set(twin.envs.TASKS) == {"grasp", "move"}


def test_make_returns_a_dm_env_environment():
    env = twin.envs.make("grasp", seed=1, images=False, belief="truth")
    try:
        assert isinstance(env, dm_env.Environment)
        assert env.control_timestep() == pytest.approx(0.04)  # 25 Hz by default
    finally:
        env.close()


@pytest.mark.parametrize("name, options, words", [
    ("push", {}, "unknown task 'push'"),
    ("grasp", {"colour": "red"}, "unknown option 'colour'"),
    ("grasp", {"image_size": (0, 64)}, "image_size"),
    ("grasp", {"image_size": "big"}, "image_size"),
    ("grasp", {"action": "torque"}, "action='torque'"),
    ("grasp", {"control_hz": 33}, "control_hz"),
    ("grasp", {"step_limit": 0}, "step_limit"),
    ("grasp", {"belief": "psychic"}, "belief"),
    ("grasp", {"piece": "dragon"}, "piece='dragon'"),
    ("grasp", {"square": "z9"}, "square='z9'"),
    ("grasp", {"shift": "edge"}, "needs a direction"),
    ("grasp", {"square": "a1", "shift": 80.0, "direction": "left"}, "off the board"),
    ("grasp", {"shift": "edge", "direction": "sideways"}, "unknown direction"),
    ("move", {"source": "e4"}, "source='e4' is empty"),
    ("move", {"target": "e8"}, "occupied"),
    ("move", {"fen": "not a fen"}, "invalid FEN"),
])
def test_bad_names_and_options_are_one_env_error_line(name, options, words):
    with pytest.raises(EnvError) as info:
        twin.envs.make(name, seed=0, **options)
    message = str(info.value)
    assert words in message and "\n" not in message
    assert isinstance(info.value, TwinError)
