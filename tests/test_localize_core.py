"""Board localization on synthetic hover images: detect -> marker pose -> world -> fit."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from twin import board_geometry, config
from twin.core.transforms import look_at_opencv
from twin.errors import BoardNotInViewError, InconsistentMarkersError, MarkersNotFoundError
from twin.perception import localize, markers, projection

INTRINSICS = config.CameraIntrinsics(width=1280, height=720)
K = INTRINSICS.matrix()
NOMINAL = config.BoardPose()
MOVED = config.BoardPose(
    x=NOMINAL.x + 0.02, y=NOMINAL.y - 0.015, yaw=math.radians(3.0), z=NOMINAL.z
)

# Synthetic top-view texture of the board on the table: 0.25 mm per texel, 0.6 m square.
TEXEL = 0.00025
HALF = 0.30
TEXELS = int(round(2 * HALF / TEXEL))
SUPERSAMPLE = 3


def hover_camera(pose: config.BoardPose = NOMINAL, dx: float = 0.0) -> np.ndarray:
    """Camera HOVER_CAMERA_HEIGHT above the nominal board centre, straight down, rank 8 up."""
    eye = [pose.x + dx, pose.y, pose.z + config.HOVER_CAMERA_HEIGHT]
    return look_at_opencv(eye, [pose.x + dx, pose.y, pose.z], up=(0.0, 1.0, 0.0))


def _texel(x: float, y: float) -> tuple[int, int]:
    """Board (x, y) -> (column, row) texel edge index (row 0 at +y)."""
    return int(round((x + HALF) / TEXEL)), int(round((HALF - y) / TEXEL))


def board_texture(skip: tuple[int, ...] = (), offsets: dict | None = None) -> np.ndarray:
    """Gray top view: table, white board border, checkered squares, the four markers."""
    offsets = offsets or {}
    tex = np.full((TEXELS, TEXELS), 110, np.uint8)
    b = config.BOARD_SIZE / 2
    c0, r0 = _texel(-b, b)
    c1, r1 = _texel(b, -b)
    tex[r0:r1, c0:c1] = 235
    grid = board_geometry.grid_points_board()
    for f in range(8):
        for r in range(8):
            if (f + r) % 2 == 0:  # a1 is dark
                ca, ra = _texel(*grid[f, r + 1])
                cb, rb = _texel(*grid[f + 1, r])
                tex[ra:rb, ca:cb] = 60
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.ARUCO_DICT))
    side = int(round(config.MARKER_SIZE / TEXEL))
    for mid, centre in board_geometry.marker_centres_board().items():
        if mid in skip:
            continue
        centre = centre + np.asarray(offsets.get(mid, (0.0, 0.0)))
        col, row = _texel(centre[0] - config.MARKER_SIZE / 2, centre[1] + config.MARKER_SIZE / 2)
        tex[row : row + side, col : col + side] = cv2.aruco.generateImageMarker(
            dictionary, mid, side, borderBits=1
        )
    return tex


_TEXTURE = board_texture()


def render(
    pose: config.BoardPose, T_world_cam: np.ndarray, texture: np.ndarray = _TEXTURE
) -> np.ndarray:
    """Warp the texture into the camera (supersampled, area-averaged), as RGB."""
    uv = np.array([[0, 0], [TEXELS - 1, 0], [TEXELS - 1, TEXELS - 1], [0, TEXELS - 1]], float)
    xy = np.column_stack([-HALF + (uv[:, 0] + 0.5) * TEXEL, HALF - (uv[:, 1] + 0.5) * TEXEL])
    px = projection.project_points(board_geometry.board_to_world(xy, pose), K, T_world_cam)
    px_big = px * SUPERSAMPLE + (SUPERSAMPLE - 1) / 2
    H = cv2.getPerspectiveTransform(uv.astype(np.float32), px_big.astype(np.float32))
    w, h = INTRINSICS.width, INTRINSICS.height
    big = cv2.warpPerspective(
        texture, H, (w * SUPERSAMPLE, h * SUPERSAMPLE), flags=cv2.INTER_LINEAR, borderValue=90
    )
    gray = cv2.resize(big, (w, h), interpolation=cv2.INTER_AREA)
    return np.repeat(gray[..., None], 3, axis=2)


def true_marker_centres(pose: config.BoardPose) -> dict[int, np.ndarray]:
    return {
        mid: board_geometry.board_to_world(c, pose)
        for mid, c in board_geometry.marker_centres_board().items()
    }


@pytest.mark.parametrize("pose", [NOMINAL, MOVED], ids=["nominal", "moved"])
def test_detected_ids_and_corners_match_projection(pose):
    T = hover_camera()
    detections = markers.detect_markers(render(pose, T))
    assert sorted(detections) == sorted(config.MARKER_IDS.values())
    truth = projection.project_board(pose, K, T).markers_px
    for mid, corners in detections.items():
        assert corners.shape == (4, 2)
        assert np.abs(corners - truth[mid]).max() < 1.0
        assert np.abs(corners - truth[mid]).max() < 0.1  # with the edge refinement


def test_opencv_corners_without_edge_refinement_are_near():
    T = hover_camera()
    raw = markers.detect_markers(render(MOVED, T), refine_edges=False)
    truth = projection.project_board(MOVED, K, T).markers_px
    assert sorted(raw) == sorted(config.MARKER_IDS.values())
    for mid, corners in raw.items():
        assert np.abs(corners - truth[mid]).max() < 2.0


def test_detect_accepts_gray_and_drops_foreign_ids():
    T = hover_camera()
    img = render(NOMINAL, T)[..., 0].copy()
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.ARUCO_DICT))
    img[300:360, 600:660] = 255
    img[310:350, 610:650] = cv2.aruco.generateImageMarker(dictionary, 17, 40, borderBits=1)
    assert sorted(markers.detect_markers(img)) == [1, 2, 3, 4]


def test_marker_pose_recovers_centre_and_object_points_order():
    T = hover_camera()
    pose = NOMINAL
    world = board_geometry.board_to_world(board_geometry.marker_corners_board(1), pose)
    corners_px = projection.project_points(world, K, T)
    rvec, tvec = markers.marker_pose(corners_px, K)
    centre_world = projection.camera_to_world(tvec, T)
    assert np.allclose(centre_world, true_marker_centres(pose)[1], atol=1e-6)
    corners3d = markers.marker_corners_in_world({1: corners_px}, K, T)[1]
    assert np.allclose(corners3d, world, atol=1e-6)
    obj = markers.marker_object_points()
    h = config.MARKER_SIZE / 2
    assert np.allclose(obj, [[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]])


@pytest.mark.parametrize("pose", [NOMINAL, MOVED], ids=["nominal", "moved"])
def test_fit_recovers_board_pose(pose):
    T = hover_camera()
    fit = localize.localize_board([render(pose, T)], K, T)
    assert abs(fit.pose.x - pose.x) < 1e-3
    assert abs(fit.pose.y - pose.y) < 1e-3
    assert abs(math.degrees(fit.pose.yaw - pose.yaw)) < 0.1
    assert abs(fit.pose.z - pose.z) < 2e-3
    assert fit.rms_mm < 1.0
    assert sorted(fit.residuals_mm) == [1, 2, 3, 4]
    truth = board_geometry.board_to_world(board_geometry.square_centres_board(), pose)
    assert fit.square_centres_world().shape == (64, 3)
    assert np.abs(fit.square_centres_world() - truth).max() < 1.5e-3
    assert fit.grid_points_world().shape == (9, 9, 3)
    assert np.allclose(fit.corners_world()[0], fit.grid_points_world()[0, 0])
    assert np.allclose(fit.corners_world()[2], fit.grid_points_world()[8, 8])


def test_fit_exact_markers_is_exact_and_handles_large_yaw():
    pose = config.BoardPose(x=0.05, y=0.42, yaw=math.radians(170.0), z=0.02)
    fit = localize.fit_board(true_marker_centres(pose))
    assert fit.rms_mm < 1e-6
    assert math.isclose(fit.pose.x, pose.x, abs_tol=1e-9)
    assert math.isclose(fit.pose.y, pose.y, abs_tol=1e-9)
    assert math.isclose(fit.pose.yaw, pose.yaw, abs_tol=1e-9)
    assert math.isclose(fit.pose.z, pose.z, abs_tol=1e-12)


def test_average_captures_semantics():
    a = {1: np.array([0.0, 0.0, 0.0]), 2: np.array([1.0, 0.0, 0.0])}
    b = {1: np.array([2.0, 0.0, 0.0])}
    avg = localize.average_captures([a, b])
    assert np.allclose(avg[1], [1.0, 0.0, 0.0]) and np.allclose(avg[2], [1.0, 0.0, 0.0])
    assert sorted(localize.average_captures([a, b], require_every=True)) == [1]
    assert localize.average_captures([]) == {}


def test_averaging_captures_reduces_noise():
    T = hover_camera()
    clean = markers.detect_markers(render(MOVED, T))
    truth = true_marker_centres(MOVED)
    rng = np.random.default_rng(0)

    def error(captures: list[dict[int, np.ndarray]]) -> float:
        avg = localize.average_captures(captures)
        return float(np.mean([np.linalg.norm(avg[m] - truth[m]) for m in truth]))

    single, averaged = [], []
    for _ in range(20):
        caps = [
            markers.markers_in_world(localize.add_pixel_noise(clean, 0.3, rng), K, T)
            for _ in range(5)
        ]
        single.append(error(caps[:1]))
        averaged.append(error(caps))
    assert np.mean(averaged) < 0.65 * np.mean(single)


def test_add_pixel_noise_shapes_and_scale():
    rng = np.random.default_rng(1)
    pts = np.zeros((1000, 4, 2))
    noisy = localize.add_pixel_noise(pts, 0.5, rng)
    assert noisy.shape == pts.shape
    assert abs(noisy.std() - 0.5) < 0.02
    d = localize.add_pixel_noise({1: np.zeros((4, 2))}, 0.0, rng)
    assert np.array_equal(d[1], np.zeros((4, 2)))


def test_missing_marker_names_its_id():
    T = hover_camera()
    image = render(NOMINAL, T, board_texture(skip=(2,)))
    with pytest.raises(MarkersNotFoundError, match=r"2 \(h1\)"):
        localize.localize_board([image], K, T)


def test_markers_moved_apart_are_inconsistent():
    T = hover_camera()
    texture = board_texture(offsets={2: (0.015, 0.0), 3: (0.015, 0.0)})
    with pytest.raises(InconsistentMarkersError, match="distances"):
        localize.localize_board([render(NOMINAL, T, texture)], K, T)


def test_marker_heights_and_rms_are_checked():
    centres = true_marker_centres(NOMINAL)
    high = dict(centres)
    high[3] = centres[3] + np.array([0.0, 0.0, 0.02])
    with pytest.raises(InconsistentMarkersError, match="heights.*id 3"):
        localize.fit_board(high)
    skewed = dict(centres)
    skewed[1] = centres[1] + np.array([0.008, 0.0, 0.0])
    with pytest.raises(InconsistentMarkersError, match="rms"):
        localize.fit_board(skewed, rms_tol_mm=1.0)


def test_blank_image_is_not_a_board_view():
    T = hover_camera()
    blank = np.full((INTRINSICS.height, INTRINSICS.width, 3), 128, np.uint8)
    assert markers.detect_markers(blank) == {}
    with pytest.raises(BoardNotInViewError):
        localize.localize_board([blank], K, T)


def test_board_partly_outside_the_image_is_not_in_view():
    T = hover_camera(dx=0.35)  # camera moved aside: the a-file markers leave the image
    image = render(NOMINAL, T)
    assert 0 < len(markers.detect_markers(image)) < 4
    with pytest.raises(MarkersNotFoundError):
        localize.localize_board([image], K, T)
    with pytest.raises(BoardNotInViewError):
        localize.localize_board([image], K, T, expected_pose=NOMINAL)
    with pytest.raises(BoardNotInViewError):
        localize.require_board_in_view(NOMINAL, K, T, INTRINSICS.width, INTRINSICS.height)
    localize.require_board_in_view(NOMINAL, K, hover_camera(), INTRINSICS.width, INTRINSICS.height)


def test_inject_hand_eye_error_identity_and_composition():
    T = hover_camera()
    assert np.allclose(localize.inject_hand_eye_error(T, np.zeros(3), np.zeros(3)), T)
    Tp = localize.inject_hand_eye_error(T, [0.01, 0.0, 0.0], [0.0, 0.0, 0.0])
    assert np.allclose(Tp[:3, 3] - T[:3, 3], T[:3, 0] * 0.01)
    Tr = localize.inject_hand_eye_error(T, np.zeros(3), [0.0, 0.0, 90.0])
    assert np.allclose(Tr[:3, 0], T[:3, 1])  # optical x turned onto optical y


@pytest.mark.parametrize(
    "translation, rotation_deg, expected_mm",
    [
        ((0.005, 0.0, 0.0), (0.0, 0.0, 0.0), 5.0),
        ((0.0, -0.004, 0.0), (0.0, 0.0, 0.0), 4.0),
        ((0.0, 0.0, 0.0), (0.5, 0.0, 0.0), config.HOVER_CAMERA_HEIGHT * math.radians(0.5) * 1e3),
        ((0.0, 0.0, 0.0), (0.0, -0.3, 0.0), config.HOVER_CAMERA_HEIGHT * math.radians(0.3) * 1e3),
    ],
)
def test_hand_eye_error_gives_expected_square_error(translation, rotation_deg, expected_mm):
    T = hover_camera()
    image = render(MOVED, T)
    believed = localize.inject_hand_eye_error(T, translation, rotation_deg)
    fit = localize.localize_board([image], K, believed)
    truth = board_geometry.board_to_world(board_geometry.square_centres_board(), MOVED)
    err_mm = np.linalg.norm((fit.square_centres_world() - truth)[:, :2], axis=1) * 1e3
    assert abs(err_mm.mean() - expected_mm) < 0.1 * expected_mm + 0.3
