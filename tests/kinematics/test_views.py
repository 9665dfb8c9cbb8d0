"""The named robot views and the arm pose of each (twin.kinematics.views)."""

import numpy as np
import pytest

from twin.core.transforms import Rotation
from twin.errors import UnknownViewError
from twin.kinematics.views import ROBOT_VIEWS, hand_camera_pose, view_arm_qpos, view_target


@pytest.mark.parametrize("view", ROBOT_VIEWS)
def test_the_hand_camera_stands_at_each_view_target(view):
    T = hand_camera_pose(view_arm_qpos(view))
    target = view_target(view)
    assert np.linalg.norm(T[:3, 3] - target[:3, 3]) < 1e-4
    assert np.linalg.norm(Rotation.from_matrix(T[:3, :3] @ target[:3, :3].T).as_rotvec()) < 1e-3


def test_a_view_that_is_not_a_robot_pose_is_a_typed_error():
    with pytest.raises(UnknownViewError, match="overview"):
        view_arm_qpos("overview")
    with pytest.raises(UnknownViewError):
        view_target("nope")
