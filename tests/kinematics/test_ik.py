"""The mink core and one site to one target pose (twin.kinematics.ik)."""

import chess
import numpy as np
import pytest

from twin import board_geometry, config
from twin.assets import robot
from twin.core.transforms import make_transform
from twin.errors import TwinError
from twin.kinematics.errors import UnreachablePoseError
from twin.kinematics.ik import solve_site_pose
from twin.kinematics.model import kinematic_model
from twin.kinematics.views import view_arm_qpos


def test_every_square_centre_is_reachable_with_the_hand_pointing_down():
    model = kinematic_model()
    # Hand z (towards the fingertips) straight down, fingers closing along the board's x.
    down = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    q = np.zeros(model.nq)
    q[:7] = view_arm_qpos("hover")
    pose = config.BoardPose()
    grasp_height = 0.012  # TCP (pad centre) above the board: the middle of a pawn's grip band
    for square in chess.SQUARES:
        target = board_geometry.square_centre_world(square, pose) + [0.0, 0.0, grasp_height]
        result = solve_site_pose(model, robot.TCP_SITE, make_transform(down, target), q,
                                 position_tolerance=5e-4, rotation_tolerance=5e-3)
        assert result.position_error < 5e-4
        q = result.qpos


def test_a_target_out_of_reach_is_a_typed_error():
    model = kinematic_model()
    q0 = np.zeros(model.nq)
    q0[:7] = robot.HOME_QPOS
    target = make_transform(np.eye(3), [0.0, 2.0, 0.3])  # two metres away: beyond the arm
    with pytest.raises(UnreachablePoseError, match="cannot reach") as info:
        solve_site_pose(model, robot.TCP_SITE, target, q0, max_iterations=50)
    assert isinstance(info.value, TwinError)


class _Line:
    """A stand-in configuration and frame: the error follows a given sequence."""

    def __init__(self, errors):
        self.errors = list(errors)
        self.k = -1

    def integrate_inplace(self, velocity, dt):
        self.k += 1

    def compute_error(self, configuration):
        return np.array([self.errors[self.k], 0, 0, self.errors[self.k], 0, 0])


def test_converge_gives_up_when_the_error_stops_dropping():
    from twin.kinematics.ik import converge

    def step(pos_err, rot_err):
        return None

    def done(pos_err, rot_err):
        return pos_err < 1e-3

    stuck = _Line([1.0, 0.5, 0.4] + [0.4] * 50)
    iterations, pos, _ = converge(stuck, stuck, step, 0.1, done, 50, patience=5)
    assert iterations is None and stuck.k == 2 + 5  # three steps of progress, then five without
    slow = _Line([0.9 ** k for k in range(1, 80)])  # 10 % a step: progress, however slow
    iterations, pos, _ = converge(slow, slow, step, 0.1, done, 100, patience=5)
    assert iterations == 66 and pos < 1e-3
    jumpy = _Line([1.0, 2.0, 3.0, 0.5, 1e-4])  # worse for a while, then better than ever
    assert converge(jumpy, jumpy, step, 0.1, done, 10, patience=3)[0] == 5
    no_patience = _Line([0.4] * 20)
    assert converge(no_patience, no_patience, step, 0.1, done, 20)[0] is None
    assert no_patience.k == 19
