"""Tests of twin.closedloop.error_model: draws, ablation and the believed camera."""

from __future__ import annotations

import numpy as np
import pytest

from twin.closedloop.error_model import SOURCES, ErrorModel, UnknownErrorSourceError

R_DOWN = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # looking down


def test_the_zero_model_draws_no_error() -> None:
    draw = ErrorModel.zero().draw(np.random.default_rng(1), R_DOWN)
    T = np.eye(4)
    assert np.allclose(draw.believed_camera(T, draw.arm_hover), T)
    assert np.allclose(draw.believed_intrinsics(np.eye(3) * 1000), np.eye(3) * 1000)
    assert draw.board_height == 0.0 and draw.image_noise == 0.0


def test_the_systematic_part_moves_the_board_by_the_fitted_plane_offset() -> None:
    model = ErrorModel((-0.004, -0.012), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    draw = model.draw(np.random.default_rng(0), R_DOWN)
    # a camera translated by t (optical frame) sees every marker moved by R t in the world
    assert np.allclose(R_DOWN @ np.array(draw.hand_eye.translation_m), [-0.004, -0.012, 0.0])


def test_draws_are_deterministic_and_ablations_keep_the_other_draws() -> None:
    a = ErrorModel().draw(np.random.default_rng(5), R_DOWN)
    b = ErrorModel().draw(np.random.default_rng(5), R_DOWN)
    assert a == b
    c = ErrorModel().without("arm").draw(np.random.default_rng(5), R_DOWN)
    assert c.arm_board == (0.0, 0.0, 0.0) and c.hand_eye == a.hand_eye
    assert c.focal_scale == a.focal_scale


@pytest.mark.parametrize("source", SOURCES)
def test_each_source_can_be_set_to_zero(source: str) -> None:
    model = ErrorModel().without(source)
    assert model != ErrorModel()
    assert ErrorModel.from_dict(model.to_dict()) == model


def test_an_unknown_source_is_named() -> None:
    with pytest.raises(UnknownErrorSourceError, match="gravity"):
        ErrorModel().without("gravity")


def test_the_believed_camera_is_the_true_one_moved_back_by_the_arm_error() -> None:
    draw = ErrorModel.zero().draw(np.random.default_rng(0), R_DOWN)
    T = np.eye(4)
    assert np.allclose(draw.believed_camera(T, (0.001, 0.0, 0.0))[:3, 3], [-0.001, 0.0, 0.0])
