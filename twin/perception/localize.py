"""Board localization: fit the 8 x 8 grid to the ArUco marker positions, as the real robot does.

The real robot (SPEC, "Board and markers") looks at the board from a high vertical view, estimates
each marker's position, averages them over several captures (5 on the robot), fits the board's
(x, y, yaw) to the marker centres by non-linear least squares and takes the board height as the
mean marker height. This module is that pipeline, pure geometry (no MuJoCo), with typed failures
and two helpers that perturb its inputs (hand-eye calibration error, pixel noise) so that the
twin can show how localization error grows with them.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from twin import board_geometry, config
from twin.core.transforms import make_transform, wrap_angle
from twin.errors import BoardNotInViewError, InconsistentMarkersError, MarkersNotFoundError
from twin.perception import markers as _markers
from twin.perception.projection import project_board

#: Default tolerances of :func:`fit_board` (twin defaults; the paper gives none).
DISTANCE_TOLERANCE = 0.010  # m, |measured - expected| of each pairwise marker distance
HEIGHT_TOLERANCE = 0.010  # m, spread (max - min) of the marker heights
RMS_TOLERANCE_MM = 5.0  # mm, rms xy residual of the fit

_CORNER_OF_ID = {mid: corner for corner, mid in config.MARKER_IDS.items()}


@dataclass(frozen=True)
class BoardFit:
    """Result of :func:`fit_board`.

    Attributes:
        pose: The fitted board pose (x, y, yaw from the fit; z the mean marker height).
        residuals_mm: Marker id -> xy distance in mm between the observed centre and the fitted
            model's.
        rms_mm: Root mean square of the residuals in mm.
        markers_world: The observed marker centres the fit used (id -> (3,)).
    """

    pose: config.BoardPose
    residuals_mm: dict[int, float]
    rms_mm: float
    markers_world: dict[int, np.ndarray] = field(default_factory=dict)

    def square_centres_world(self) -> np.ndarray:
        """Return the (64, 3) square centres in the world, indexed by python-chess square."""
        return board_geometry.board_to_world(board_geometry.square_centres_board(), self.pose)

    def grid_points_world(self) -> np.ndarray:
        """Return the (9, 9, 3) grid intersections in the world (see ``grid_points_board``)."""
        return board_geometry.board_to_world(board_geometry.grid_points_board(), self.pose)

    def corners_world(self) -> np.ndarray:
        """Return the (4, 3) outer playing-area corners a1, h1, h8, a8 in the world."""
        return board_geometry.board_to_world(
            board_geometry.playing_area_corners_board(), self.pose
        )


def average_captures(
    captures: Sequence[dict[int, np.ndarray]], require_every: bool = False
) -> dict[int, np.ndarray]:
    """Average marker positions over several captures.

    Args:
        captures: One dict per capture, marker id -> position (3,) (or any fixed shape).
        require_every: If False (default), a marker seen in at least one capture is kept and
            averaged over the captures that saw it (a marker briefly missed by the detector does
            not spoil the localization). If True, only markers seen in every capture are kept.

    Returns:
        Marker id -> mean position. Empty if no capture saw any marker.
    """
    seen: dict[int, list[np.ndarray]] = {}
    for capture in captures:
        for mid, p in capture.items():
            seen.setdefault(int(mid), []).append(np.asarray(p, dtype=float))
    n = len(captures)
    return {
        mid: np.mean(ps, axis=0)
        for mid, ps in sorted(seen.items())
        if not require_every or len(ps) == n
    }


def _missing_message(missing: Sequence[int]) -> str:
    names = ", ".join(f"{mid} ({_CORNER_OF_ID[mid]})" for mid in missing)
    return f"board markers not found: id {names}"


def check_markers(
    marker_world: dict[int, np.ndarray],
    distance_tol: float = DISTANCE_TOLERANCE,
    height_tol: float = HEIGHT_TOLERANCE,
) -> None:
    """Check that marker centres can be those of the known flat board.

    Args:
        marker_world: Marker id -> world centre (3,); ids not on the board are ignored.
        distance_tol: Allowed error in metres of each of the six pairwise distances.
        height_tol: Allowed spread (max - min) in metres of the marker heights.

    Raises:
        BoardNotInViewError: No board marker at all.
        MarkersNotFoundError: Some of the four markers are missing (the message names them).
        InconsistentMarkersError: A pairwise distance or the height spread is out of tolerance.
    """
    ids = _markers.BOARD_MARKER_IDS
    present = [mid for mid in ids if mid in marker_world]
    if not present:
        raise BoardNotInViewError("no board marker seen: the view does not contain the board")
    missing = [mid for mid in ids if mid not in marker_world]
    if missing:
        raise MarkersNotFoundError(_missing_message(missing))
    model = board_geometry.marker_centres_board()
    obs = {mid: np.asarray(marker_world[mid], dtype=float) for mid in ids}
    bad = []
    for a, b in itertools.combinations(ids, 2):
        expected = float(np.linalg.norm(model[a] - model[b]))
        measured = float(np.linalg.norm(obs[a] - obs[b]))
        if abs(measured - expected) > distance_tol:
            bad.append(f"{a}-{b}: {measured * 1e3:.1f} mm, expected {expected * 1e3:.1f} mm")
    if bad:
        raise InconsistentMarkersError(
            f"marker distances off by more than {distance_tol * 1e3:.1f} mm: " + "; ".join(bad)
        )
    heights = {mid: obs[mid][2] for mid in ids}
    lo, hi = min(heights, key=heights.get), max(heights, key=heights.get)
    if heights[hi] - heights[lo] > height_tol:
        raise InconsistentMarkersError(
            f"marker heights differ by {(heights[hi] - heights[lo]) * 1e3:.1f} mm "
            f"(more than {height_tol * 1e3:.1f} mm): id {hi} at {heights[hi] * 1e3:.1f} mm, "
            f"id {lo} at {heights[lo] * 1e3:.1f} mm"
        )


def fit_board(
    marker_world: dict[int, np.ndarray],
    distance_tol: float = DISTANCE_TOLERANCE,
    height_tol: float = HEIGHT_TOLERANCE,
    rms_tol_mm: float = RMS_TOLERANCE_MM,
) -> BoardFit:
    """Fit the board pose to the four marker centres.

    Minimises, by ``scipy.optimize.least_squares`` over (x, y, yaw), the xy distances between the
    observed marker centres and :func:`twin.board_geometry.marker_centres_board` mapped by the
    pose. The initial guess is the centroid of the markers and the a1 -> h1 direction; the board
    height is the mean marker height.

    Args:
        marker_world: Marker id -> world centre (3,), e.g. from :func:`average_captures`.
        distance_tol: See :func:`check_markers`.
        height_tol: See :func:`check_markers`.
        rms_tol_mm: Largest acceptable rms residual of the fit in mm.

    Returns:
        The fit.

    Raises:
        BoardNotInViewError: No board marker at all.
        MarkersNotFoundError: Fewer than four markers.
        InconsistentMarkersError: Distances, heights or the fit's rms out of tolerance.
    """
    check_markers(marker_world, distance_tol, height_tol)
    ids = _markers.BOARD_MARKER_IDS
    model = board_geometry.marker_centres_board()
    m = np.stack([model[mid] for mid in ids])  # (4, 2)
    p = np.stack([np.asarray(marker_world[mid], dtype=float) for mid in ids])  # (4, 3)
    a1, h1 = config.MARKER_IDS["a1"], config.MARKER_IDS["h1"]
    d_obs = np.asarray(marker_world[h1], dtype=float)[:2] - np.asarray(marker_world[a1])[:2]
    d_mod = model[h1] - model[a1]
    yaw0 = math.atan2(d_obs[1], d_obs[0]) - math.atan2(d_mod[1], d_mod[0])
    centroid = p[:, :2].mean(axis=0) - board_geometry.board_rotation(yaw0)[:2, :2] @ m.mean(axis=0)

    def residuals(params: np.ndarray) -> np.ndarray:
        x, y, yaw = params
        R = board_geometry.board_rotation(yaw)[:2, :2]
        return (m @ R.T + np.array([x, y]) - p[:, :2]).ravel()

    result = least_squares(residuals, x0=np.array([*centroid, yaw0]), method="lm")
    x, y, yaw = result.x
    r = residuals(result.x).reshape(-1, 2)
    per_marker = np.linalg.norm(r, axis=1) * 1e3
    rms = float(np.sqrt(np.mean(per_marker**2)))
    residuals_mm = {mid: float(v) for mid, v in zip(ids, per_marker)}
    if rms > rms_tol_mm:
        worst = max(residuals_mm, key=residuals_mm.get)
        raise InconsistentMarkersError(
            f"board fit rms {rms:.2f} mm exceeds {rms_tol_mm:.2f} mm "
            f"(worst: id {worst}, {residuals_mm[worst]:.2f} mm)"
        )
    pose = config.BoardPose(x=float(x), y=float(y), yaw=wrap_angle(float(yaw)), z=float(p[:, 2].mean()))
    return BoardFit(
        pose=pose,
        residuals_mm=residuals_mm,
        rms_mm=rms,
        markers_world={mid: marker_world[mid] for mid in ids},
    )


def require_board_in_view(
    fit_or_pose,
    K: np.ndarray,
    T_world_cam: np.ndarray,
    width: int,
    height: int,
    include_markers: bool = True,
) -> None:
    """Raise unless the board, projected through the camera, lies inside the image.

    Args:
        fit_or_pose: A :class:`BoardFit` or :class:`twin.config.BoardPose`.
        K: 3x3 intrinsic matrix.
        T_world_cam: 4x4 pose of the optical frame.
        width: Image width in pixels.
        height: Image height in pixels.
        include_markers: Also require the four markers inside the image.

    Raises:
        BoardNotInViewError: Part of the board is behind the camera or outside the image.
    """
    geometry = project_board(fit_or_pose, K, T_world_cam)
    if not geometry.inside_image(width, height, include_markers=include_markers):
        raise BoardNotInViewError(
            "the projected board falls outside the image"
            if geometry.all_in_front
            else "the board is (partly) behind the camera"
        )


def localize_board(
    images: Sequence[np.ndarray],
    K: np.ndarray,
    T_world_cam: np.ndarray | Sequence[np.ndarray],
    expected_pose: config.BoardPose | None = None,
    require_every: bool = False,
    **fit_kwargs: float,
) -> BoardFit:
    """Localize the board from K captures: detect, estimate marker poses, average, fit.

    Args:
        images: The captures (RGB or gray uint8).
        K: 3x3 intrinsic matrix.
        T_world_cam: The believed camera pose, one for all captures or one per capture.
        expected_pose: Optional prior board pose. When markers are missing and the prior
            projects (part of) the board outside the image, :class:`BoardNotInViewError` is
            raised instead of :class:`MarkersNotFoundError`.
        require_every: See :func:`average_captures`.
        **fit_kwargs: Tolerances passed to :func:`fit_board`.

    Returns:
        The fit.

    Raises:
        BoardNotInViewError, MarkersNotFoundError, InconsistentMarkersError: See :func:`fit_board`.
    """
    if len(images) == 0:
        raise ValueError("localize_board needs at least one image")
    T = np.asarray(T_world_cam, dtype=float)
    poses = [T] * len(images) if T.ndim == 2 else list(T)
    if len(poses) != len(images):
        raise ValueError("one camera pose per image, or a single one")
    captures = [
        _markers.markers_in_world(_markers.detect_markers(img), K, Tc)
        for img, Tc in zip(images, poses)
    ]
    averaged = average_captures(captures, require_every=require_every)
    missing = [mid for mid in _markers.BOARD_MARKER_IDS if mid not in averaged]
    if missing and averaged and expected_pose is not None:
        h, w = np.asarray(images[0]).shape[:2]
        require_board_in_view(expected_pose, K, poses[0], w, h, include_markers=True)
    return fit_board(averaged, **fit_kwargs)


def inject_hand_eye_error(
    T_world_cam: np.ndarray, translation_m: np.ndarray, rotation_deg: np.ndarray
) -> np.ndarray:
    """Perturb a camera pose by a hand-eye calibration error.

    The error is a rigid transform in the camera's own optical frame (the hand-eye transform is
    the last factor of ``T_world_cam = T_world_flange @ T_flange_cam``), so the returned pose is
    ``T_world_cam @ dT``.

    Args:
        T_world_cam: The true 4x4 camera pose.
        translation_m: (3,) translation error in metres, in the optical frame.
        rotation_deg: (3,) rotation error as a rotation vector in degrees (for small errors,
            rotations about the optical x, y, z axes).

    Returns:
        The 4x4 pose the localizer believes.
    """
    dR = Rotation.from_rotvec(np.radians(np.asarray(rotation_deg, dtype=float))).as_matrix()
    return np.asarray(T_world_cam, dtype=float) @ make_transform(dR, translation_m)


def add_pixel_noise(corners, sigma_px: float, rng: np.random.Generator):
    """Add isotropic Gaussian noise to corner pixels (camera noise).

    Args:
        corners: An array of pixel coordinates (..., 2), or a detections dict id -> (4, 2).
        sigma_px: Standard deviation in pixels of each coordinate.
        rng: Random generator.

    Returns:
        The noisy corners, of the same type and shape as ``corners``.
    """
    if isinstance(corners, dict):
        return {mid: add_pixel_noise(c, sigma_px, rng) for mid, c in corners.items()}
    c = np.asarray(corners, dtype=float)
    return c + rng.normal(0.0, sigma_px, size=c.shape)
