"""The simulated robot's localization scene (twin.perception.localization_scene): ground truth,
capture settings, seeded board placements and light changes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from twin import config
from twin.perception.localization_scene import (DEFAULT_MAX_SHIFT, DEFAULT_MAX_YAW_DEG,
                                                CameraSettings, build_localization_scene,
                                                random_light_perturbation, randomized_board_pose,
                                                seed_streams, true_board_pose)

CAMERA = CameraSettings(width=320, height=180)
MOVED = config.BoardPose(
    x=config.BoardPose().x + 0.02,
    y=config.BoardPose().y - 0.01,
    yaw=math.radians(4.0),
    z=config.BoardPose().z,
)


@pytest.mark.slow
def test_ground_truth_is_the_built_pose():
    scene = build_localization_scene(board_pose=MOVED, camera=CAMERA)
    truth = true_board_pose(scene)
    assert truth.x == pytest.approx(MOVED.x, abs=1e-9)
    assert truth.y == pytest.approx(MOVED.y, abs=1e-9)
    assert truth.yaw == pytest.approx(MOVED.yaw, abs=1e-9)
    assert truth.z == pytest.approx(MOVED.z, abs=1e-9)


def test_the_capture_defaults_are_the_robots_camera():
    camera = CameraSettings()
    assert (camera.width, camera.height) == (config.CAMERA_WIDTH, config.CAMERA_HEIGHT)
    assert camera.auto_exposure and camera.sensor_noise > 0 and camera.light_jitter > 0


def test_seed_streams_repeat_and_are_independent():
    a, b = seed_streams(1), seed_streams(1)
    assert len(a) == 3
    draws = [g.uniform(size=4) for g in a]
    assert all(np.array_equal(d, g.uniform(size=4)) for d, g in zip(draws, b))
    assert not np.array_equal(draws[0], draws[1])
    assert not np.array_equal(seed_streams(2)[0].uniform(size=4), draws[0])


def test_randomized_board_poses_stay_in_their_bounds():
    rng = np.random.default_rng(0)
    base = config.BoardPose()
    poses = [randomized_board_pose(rng) for _ in range(200)]
    dx = np.array([p.x - base.x for p in poses])
    dyaw = np.degrees([p.yaw - base.yaw for p in poses])
    assert np.abs(dx).max() <= DEFAULT_MAX_SHIFT and np.abs(dx).max() > 0.8 * DEFAULT_MAX_SHIFT
    assert np.abs(dyaw).max() <= DEFAULT_MAX_YAW_DEG
    assert all(p.z == base.z for p in poses)
    assert randomized_board_pose(np.random.default_rng(0), max_shift=0.0, max_yaw_deg=0.0) == base


def test_light_perturbations_are_drawn_in_their_ranges():
    change = random_light_perturbation(3, np.random.default_rng(5), intensity=(0.9, 1.1),
                                       direction_deg=10.0, position_m=0.05)
    scales, rotvecs, shifts = change.scales, change.rotvecs, change.shifts
    headlight = change.headlight_scale
    assert len(scales) == len(rotvecs) == len(shifts) == 3
    assert all(0.9 <= s <= 1.1 for s in scales) and 0.9 <= headlight <= 1.1
    assert all(np.linalg.norm(r) <= math.radians(10.0) for r in rotvecs)
    assert all(np.abs(s).max() <= 0.05 for s in shifts)
