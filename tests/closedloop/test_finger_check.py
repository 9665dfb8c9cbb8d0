"""Tests of twin.closedloop.finger_check: the calibration measured on the gripper in the image."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import trimesh

from twin.closedloop.error_model import ErrorModel
from twin.closedloop.finger_check import MIN_POINTS, check_hand_eye


def _box_cloud(shift: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """A finger-sized box's model points and the camera-facing half of it, moved by ``shift``."""
    box = trimesh.creation.box(extents=(0.025, 0.0125, 0.06))
    points, faces = trimesh.sample.sample_surface_even(box, 8000, seed=1)
    camera = np.array([0.05, 0.08, 0.12])
    facing = np.einsum("ij,ij->i", box.face_normals[faces], camera - points) > 0
    model = np.asarray(points[facing])
    seen = model[rng.random(len(model)) < 0.4]
    seen = seen + shift + rng.normal(0, 3e-4, seen.shape)
    return model, seen


def test_the_fit_recovers_a_known_translation_from_a_partial_view() -> None:
    rng = np.random.default_rng(0)
    shift = np.array([0.004, -0.009, 0.0005])
    model, seen = _box_cloud(shift, rng)
    check = check_hand_eye(seen, model)
    assert check.found
    assert check.offset == pytest.approx(shift, abs=3e-4)
    assert check.points > MIN_POINTS


def test_too_few_points_make_no_check() -> None:
    rng = np.random.default_rng(0)
    model, seen = _box_cloud(np.zeros(3), rng)
    check = check_hand_eye(seen[:MIN_POINTS - 1], model)
    assert not check.found and np.all(check.offset == 0)
    assert not check_hand_eye(seen, model[:0]).found


@pytest.mark.slow
def test_a_calibration_error_is_measured_and_the_grasp_recovers(pawn_rig) -> None:
    rig = pawn_rig
    bias = (0.012, -0.011)  # a calibration that puts the board 12 and 11 mm off
    model = replace(ErrorModel.zero(), hand_eye_bias_board=bias)
    checked = rig.run(0, 5, model, recentre=True, hand_eye_check=True)
    look = checked.look
    assert look["hand_eye"]["found"], look
    # The gripper's points move as the board's do: by the bias, on the board plane.
    assert np.array(look["hand_eye"]["offset_mm"][:2]) == pytest.approx(np.array(bias) * 1e3,
                                                                           abs=0.8)
    assert checked.correct, checked.detail
    assert np.all(np.abs(checked.grasp_offset) < 0.002)
    # The same error without the check: the look finds the piece through the wrong camera, and
    # the fingers come down beside it.
    unchecked = rig.run(0, 5, model, recentre=True, hand_eye_check=False)
    assert np.hypot(*unchecked.grasp_offset) > 0.012
    assert np.hypot(*checked.belief_error) > 0.012  # before the check: the localized board


def test_the_gripper_is_sampled_once_per_process(monkeypatch) -> None:
    from twin.closedloop import finger_check
    from twin.scenes.builder import SceneConfig, build_scene

    calls = []
    sample = trimesh.sample.sample_surface_even

    def counted(*args, **kwargs):
        calls.append(1)
        return sample(*args, **kwargs)

    monkeypatch.setattr(trimesh.sample, "sample_surface_even", counted)
    monkeypatch.setattr(finger_check, "_SAMPLES", {})
    first = finger_check.GripperModel(build_scene(SceneConfig()))
    sampled = len(calls)
    assert sampled > 0
    # another scene (other pieces, so other body ids before the robot's) samples nothing new
    second = finger_check.GripperModel(build_scene(SceneConfig(fen="8/8/8/8/8/8/8/4K2k w - - 0 1")))
    assert len(calls) == sampled
    assert len(first._surfaces) == len(second._surfaces)
    for a, b in zip(first._surfaces, second._surfaces):
        assert np.array_equal(a.points, b.points) and np.array_equal(a.normals, b.normals)
