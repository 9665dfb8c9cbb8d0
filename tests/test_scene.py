"""The scene: markers in the hover view, pieces in the ready view, settling, export."""

import itertools

import chess
import mujoco
import numpy as np
import pytest

from twin import board_geometry, config
from twin.assets.board import aruco_dictionary
from twin.kinematics.views import ROBOT_VIEWS
from twin.scenes.builder import PANDA_PREFIX, SceneConfig, build_scene, piece_body_name
from twin.scenes.export import export_scene
from twin.scenes.render import SceneRenderer, extrinsics, intrinsics

import cv2

EMPTY_FEN = "8/8/8/8/8/8/8/8 w - - 0 1"


def _project(points_world: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray) -> np.ndarray:
    T_cam_world = np.linalg.inv(T_world_cam)
    cam = points_world @ T_cam_world[:3, :3].T + T_cam_world[:3, 3]
    px = cam @ K.T
    return px[:, :2] / px[:, 2:3]


def test_hover_view_shows_the_four_markers_where_the_camera_model_puts_them(start_scene):
    width, height = 960, 540
    with SceneRenderer(start_scene) as renderer:
        image = renderer.render("hover", width, height)
    detector = cv2.aruco.ArucoDetector(aruco_dictionary())
    corners, ids, _ = detector.detectMarkers(cv2.cvtColor(image, cv2.COLOR_RGB2GRAY))
    assert ids is not None and sorted(ids.ravel().tolist()) == [1, 2, 3, 4]
    K = intrinsics(start_scene, "hover", width, height).matrix()
    T = extrinsics(start_scene, "hover")
    pose = start_scene.config.board_pose
    for marker_corners, marker_id in zip(corners, ids.ravel()):
        truth = _project(board_geometry.board_to_world(
            board_geometry.marker_corners_board(int(marker_id)), pose), K, T)
        # Same corner order as OpenCV's, and the intrinsics agree with MuJoCo's projection.
        assert np.abs(marker_corners[0] - truth).max() < 1.5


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
        px = _project(board_geometry.board_to_world(quad, pose), K, T)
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


def test_start_position_settles_upright_and_in_place():
    scene = build_scene()
    model, data = scene.model, scene.data
    start = {p.name: scene.piece_pose(p.name)[0] for p in scene.placements}
    for _ in range(int(round(2.0 / model.opt.timestep))):
        mujoco.mj_step(model, data)
    assert np.isfinite(data.qpos).all()
    for place in scene.placements:
        pos, rot = scene.piece_pose(place.name)
        tilt = np.degrees(np.arccos(np.clip(rot[2, 2], -1.0, 1.0)))
        assert tilt < 2.0, f"{place.name} tilted by {tilt:.2f} deg"
        moved = np.linalg.norm(pos - start[place.name])
        assert moved < 0.001, f"{place.name} moved {moved * 1000:.2f} mm"


def test_pieces_follow_the_fen_with_offsets_and_face_the_opponent():
    fen = "4k3/8/8/8/8/8/8/1N2K3 w - - 0 1"
    scene = build_scene(SceneConfig(fen=fen, offsets={chess.B1: (0.004, -0.002)}, reserve=False))
    names = sorted(p.name for p in scene.placements)
    assert names == ["Ke1", "Nb1", "ke8"]
    pos, rot = scene.piece_pose("Nb1")
    expected = board_geometry.square_centre_world(chess.B1, config.BoardPose())
    assert np.allclose(pos[:2], expected[:2] + [0.004, -0.002], atol=1e-9)
    # The white knight's head (+y of the piece) faces Black; the black king is turned round.
    assert rot[:, 1] @ [0.0, 1.0, 0.0] > 0.999
    _, rot_k = scene.piece_pose("ke8")
    assert rot_k[:, 1] @ [0.0, -1.0, 0.0] > 0.999


def test_seed_jitters_pieces_reproducibly():
    a = build_scene(SceneConfig(seed=3, reserve=False)).placements
    b = build_scene(SceneConfig(seed=3, reserve=False)).placements
    c = build_scene(SceneConfig(seed=4, reserve=False)).placements
    assert a == b and a != c
    assert max(abs(d) for p in a for d in p.offset) <= 0.003 + 1e-12


def test_exported_mjcf_reloads_on_its_own(tmp_path, start_scene):
    xml = export_scene(start_scene, tmp_path / "scene")
    model = mujoco.MjModel.from_xml_path(str(xml))
    assert model.nbody == start_scene.model.nbody
    assert model.ngeom == start_scene.model.ngeom
    assert model.ncam == start_scene.model.ncam
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    body = piece_body_name("Ke1")
    assert np.allclose(data.body(body).xpos, start_scene.data.body(body).xpos, atol=1e-6)


def test_unknown_view_is_a_typed_error(start_scene):
    from twin.errors import UnknownViewError

    with SceneRenderer(start_scene) as renderer, pytest.raises(UnknownViewError, match="nope"):
        renderer.render("nope", 64, 36)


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
