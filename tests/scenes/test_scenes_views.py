"""Tests of twin.scenes.views: what each named view of a scene shows."""

import itertools

import chess
import mujoco
import numpy as np

import cv2
import pytest

from twin import board_geometry, config
from twin.kinematics.views import ROBOT_VIEWS
from twin.scenes import views
from twin.scenes.builder import PANDA_PREFIX, SceneConfig, build_scene
from twin.scenes.render import SceneRenderer, camera_name, extrinsics, intrinsics

from pinhole import project

EMPTY_FEN = "8/8/8/8/8/8/8/8 w - - 0 1"


def test_the_views_are_the_robot_views_the_hand_and_the_overview(start_scene):
    assert views.VIEWS[:len(ROBOT_VIEWS)] == ROBOT_VIEWS
    assert views.VIEWS[len(ROBOT_VIEWS):] == ("hand", "overview")
    assert len(set(views.VIEWS)) == len(views.VIEWS)
    for view in views.VIEWS:  # every view is a camera of the scene
        assert start_scene.model.camera(camera_name(start_scene, view)).id >= 0


def test_each_occupied_square_changes_its_region_of_the_ready_view(start_scene):
    width, height = 640, 360
    empty = build_scene(SceneConfig(fen=EMPTY_FEN))
    with SceneRenderer(start_scene) as r_full, SceneRenderer(empty) as r_empty:
        full = r_full.render("ready", width, height).astype(float)
        bare = r_empty.render("ready", width, height).astype(float)
    K = intrinsics(start_scene, "ready", width, height).matrix()
    T = extrinsics(start_scene, "ready")
    pose = start_scene.config.board_pose
    half = config.SQUARE_SIZE / 2
    for square in chess.SQUARES:
        centre = board_geometry.square_centre_board(square)
        quad = centre + np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
        px = project(board_geometry.board_to_world(quad, pose), K, T)
        mask = np.zeros((height, width), np.uint8)
        cv2.fillConvexPoly(mask, np.rint(px).astype(np.int32), 1)
        assert mask.sum() > 50, f"{chess.square_name(square)} is too small in the ready view"
        diff = np.abs(full - bare).sum(axis=2)[mask > 0].mean()
        if start_scene.board.piece_at(square):
            assert diff > 8.0, f"{chess.square_name(square)} looks empty (diff {diff:.1f})"


def test_hand_camera_in_ready_pose_sees_what_the_ready_view_sees(start_scene):
    with SceneRenderer(start_scene) as renderer:
        ready = renderer.render("ready", 320, 180).astype(float)
        hand = renderer.render("hand", 320, 180).astype(float)
    assert np.abs(ready - hand).mean() < 1.0
    T_ready = extrinsics(start_scene, "ready")
    T_hand = extrinsics(start_scene, "hand")
    assert np.abs(T_ready - T_hand).max() < 1e-4


@pytest.mark.parametrize("view", ROBOT_VIEWS)
def test_the_robot_views_see_every_square_clear_of_the_arm(view):
    """With the arm in a view's pose, nothing of the robot (its finger above all) stands between
    the camera and a king-tall column on any square: each ray reaches the column unobstructed.

    The camera sits inside the hand's mesh (invisible from within), so the hand body itself is
    left out of the rays; the fingers are bodies of their own."""
    scene = build_scene(SceneConfig(fen=EMPTY_FEN, arm_pose=view, reserve=False))
    m, d = scene.model, scene.data
    mujoco.mj_forward(m, d)
    eye = d.cam_xpos[m.camera(view).id].copy()
    hand = m.body(PANDA_PREFIX + "hand").id
    pose = scene.config.board_pose
    king_height, king_width = config.PIECE_DIMENSIONS[chess.KING]
    # The column's axis and its outline, a king's width, at four heights.
    around = [(0.0, 0.0)] + [(king_width / 2 * np.cos(a), king_width / 2 * np.sin(a))
                             for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)]
    geom = np.zeros(1, np.int32)
    blocked = []
    for square in chess.SQUARES:
        base = board_geometry.square_centre_world(square, pose)
        for (dx, dy), height in itertools.product(around, np.linspace(0.01, king_height, 4)):
            point = base + [dx, dy, height]
            ray = point - eye
            dist = float(np.linalg.norm(ray))
            hit = mujoco.mj_ray(m, d, eye, ray / dist, None, 1, hand, geom)
            if 0 <= hit < dist - 1e-3:
                blocked.append(f"{chess.square_name(square)} at {height * 1000:.0f} mm by "
                               f"{m.body(m.geom_bodyid[geom[0]]).name}")
    assert not blocked, f"{view}: " + "; ".join(blocked[:8])
