"""ArUco markers of the board: detection in an image and pose from the camera intrinsics.

The board carries four DICT_4X4_50 markers of :data:`twin.config.MARKER_SIZE` (SPEC: id 1 at a1,
2 at h1, 3 at h8, 4 at a8). As on the real robot, each marker's pose is estimated on its own from
its four corners (``cv2.solvePnP`` with ``SOLVEPNP_IPPE_SQUARE``) and mapped to the world through
the camera pose the robot believes.
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

from twin import config
from twin.errors import InconsistentMarkersError
from twin.perception.projection import camera_to_world

BOARD_MARKER_IDS: tuple[int, ...] = tuple(sorted(config.MARKER_IDS.values()))
#: Cells along a DICT_4X4 marker's side: 4 data bits plus a one-bit black border on each side.
MARKER_CELLS = 4 + 2


@lru_cache(maxsize=1)
def _detector() -> cv2.aruco.ArucoDetector:
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.ARUCO_DICT))
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    params.cornerRefinementMinAccuracy = 0.01
    if hasattr(params, "relativeCornerRefinmentWinSize"):  # (sic) OpenCV >= 4.9
        params.relativeCornerRefinmentWinSize = 0.5  # half a cell; the default 0.3 is too small
    return cv2.aruco.ArucoDetector(dictionary, params)


def _to_gray(image: np.ndarray) -> np.ndarray:
    img = np.asarray(image)
    if img.dtype != np.uint8:
        raise ValueError(f"detect_markers expects a uint8 image, got {img.dtype}")
    if img.ndim == 3 and img.shape[2] == 1:
        img = img[..., 0]
    if img.ndim == 2:
        return np.ascontiguousarray(img)
    if img.ndim == 3 and img.shape[2] == 3:
        return cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_RGB2GRAY)
    if img.ndim == 3 and img.shape[2] == 4:
        return cv2.cvtColor(np.ascontiguousarray(img), cv2.COLOR_RGBA2GRAY)
    raise ValueError(f"detect_markers expects HxW or HxWx3 image, got shape {img.shape}")


def _edge_line(
    img: np.ndarray,
    p0: np.ndarray,
    p1: np.ndarray,
    centre: np.ndarray,
    s: np.ndarray,
    t: np.ndarray,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Locate one side's outer edge along profiles across it and fit a line, robustly.

    Returns:
        ``(point, direction)`` of the line, or None if too few profiles cross an edge.
    """
    d = (p1 - p0) / np.linalg.norm(p1 - p0)
    n = np.array([d[1], -d[0]])
    if np.dot(n, (p0 + p1) / 2 - centre) < 0:
        n = -n  # outward normal: from the black border to the white surround
    base = p0 + t[:, None] * (p1 - p0)
    pts = (base[:, None, :] + s[None, :, None] * n).astype(np.float32)
    profile = cv2.remap(
        img, pts[..., 0], pts[..., 1], cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE
    )
    weight = np.clip(np.diff(profile, axis=1), 0.0, None)
    # Keep only the lobe of the strongest rise (the marker's edge), not a weaker rise beside it
    # (a shadow's edge across the quiet zone): the run of steps above a twentieth of the peak.
    peak = np.argmax(weight, axis=1)
    level = 0.05 * weight[np.arange(len(weight)), peak][:, None]
    above = weight > level
    idx = np.arange(weight.shape[1])[None, :]
    left = np.where(~above & (idx < peak[:, None]), idx, -1).max(axis=1)
    right = np.where(~above & (idx > peak[:, None]), idx, weight.shape[1]).min(axis=1)
    weight = np.where((idx > left[:, None]) & (idx < right[:, None]), weight, 0.0)
    total = weight.sum(axis=1)
    ok = total > 0
    if ok.sum() < 3:
        return None
    mids = (s[:-1] + s[1:]) / 2
    offset = (weight[ok] * mids).sum(axis=1) / total[ok]
    edge = base[ok] + offset[:, None] * n
    # Drop profiles whose edge lies off the line (a shadow or a piece across the quiet zone, or
    # a side whose initial corner was far off), then refit.
    keep = np.ones(len(edge), dtype=bool)
    for _ in range(2):
        mean = edge[keep].mean(axis=0)
        _, _, vt = np.linalg.svd(edge[keep] - mean)
        normal = np.array([-vt[0][1], vt[0][0]])
        r = np.abs((edge - mean) @ normal)
        new = r <= max(0.25, 3.0 * 1.4826 * float(np.median(r[keep])))
        if new.sum() < max(3, len(edge) // 3) or np.array_equal(new, keep):
            break
        keep = new
    mean = edge[keep].mean(axis=0)
    _, _, vt = np.linalg.svd(edge[keep] - mean)
    return mean, vt[0]


def refine_corners_edges(
    gray: np.ndarray,
    corners_px: np.ndarray,
    window_cells: float = 0.6,
    samples: int = 24,
    iterations: int = 3,
    max_move_cells: float = 1.0,
) -> np.ndarray:
    """Refine a marker's corners by fitting straight lines to its four outer edges.

    OpenCV's corner refinement works in a window of a fraction of a marker cell around each
    corner; on small markers (a few pixels per cell, as in the hover view) it leaves errors of
    0.3 to 1.5 px, mostly outward, which bias the marker depth by centimetres; a shadow across
    the quiet zone at a corner can pull its contour corner out by most of a cell. This step
    locates the outer black-to-white edge along each side to sub-pixel precision (centroid of the
    positive intensity gradient across the edge, ``samples`` profiles between 15 % and 85 % of
    the side), fits a line to each side with outlier rejection and intersects adjacent lines;
    it repeats from the refined corners (``iterations`` times at most) so that a far-off initial
    corner is pulled in.

    Args:
        gray: The gray image (HxW).
        corners_px: (4, 2) initial corners in OpenCV's order.
        window_cells: Half-width of each profile across the edge, in marker cells (below one,
            so that the inner bits do not enter the profile).
        samples: Profiles per side.
        iterations: Largest number of refinement passes.
        max_move_cells: Largest accepted move of a corner from its initial place, in cells.

    Returns:
        (4, 2) refined corners; the initial corners if the refinement is ill-conditioned or moves
        a corner by more than ``max_move_cells``.
    """
    c0 = np.asarray(corners_px, dtype=float).reshape(4, 2)
    img = np.asarray(gray, dtype=np.float32)
    cell = float(np.mean(np.linalg.norm(np.roll(c0, -1, axis=0) - c0, axis=1))) / MARKER_CELLS
    half = window_cells * cell
    s = np.arange(-half, half + 1e-9, 0.25)
    if len(s) < 4:
        return c0
    t = np.linspace(0.15, 0.85, samples)
    c = c0
    for _ in range(max(1, iterations)):
        centre = c.mean(axis=0)
        lines = [_edge_line(img, c[k], c[(k + 1) % 4], centre, s, t) for k in range(4)]
        if any(line is None for line in lines):
            return c0
        refined = np.empty((4, 2))
        for k in range(4):
            (m0, d0), (m1, d1) = lines[(k - 1) % 4], lines[k]
            A = np.column_stack([d0, -d1])
            if abs(np.linalg.det(A)) < 1e-3:
                return c0
            a, _ = np.linalg.solve(A, m1 - m0)
            refined[k] = m0 + a * d0
        moved = float(np.max(np.linalg.norm(refined - c, axis=1)))
        c = refined
        if moved < 0.02:
            break
    if np.max(np.linalg.norm(c - c0, axis=1)) > max_move_cells * cell:
        return c0
    return c


def detect_markers(image: np.ndarray, refine_edges: bool = True) -> dict[int, np.ndarray]:
    """Detect the board's ArUco markers in an image.

    Args:
        image: HxWx3 RGB (or HxWx4 RGBA, or HxW gray) uint8 image.
        refine_edges: After OpenCV's sub-pixel corner refinement, refine the corners further with
            :func:`refine_corners_edges` (default). False gives OpenCV's corners unchanged.

    Returns:
        Marker id -> (4, 2) float64 corner pixels in OpenCV's order (the marker image's top-left,
        top-right, bottom-right, bottom-left), sub-pixel refined. Ids that are not on the board
        are dropped.

    Raises:
        InconsistentMarkersError: A board marker id was detected more than once.
    """
    gray = _to_gray(image)
    corners, ids, _ = _detector().detectMarkers(gray)
    found: dict[int, np.ndarray] = {}
    if ids is None:
        return found
    for c, mid in zip(corners, np.asarray(ids).ravel()):
        mid = int(mid)
        if mid not in BOARD_MARKER_IDS:
            continue
        if mid in found:
            raise InconsistentMarkersError(f"marker id {mid} detected more than once")
        c = np.asarray(c, dtype=float).reshape(4, 2)
        found[mid] = refine_corners_edges(gray, c) if refine_edges else c
    return dict(sorted(found.items()))


def marker_object_points(size: float = config.MARKER_SIZE) -> np.ndarray:
    """Return the (4, 3) corners of a marker in its own frame, in OpenCV's IPPE_SQUARE order.

    The order is (-s/2, s/2, 0), (s/2, s/2, 0), (s/2, -s/2, 0), (-s/2, -s/2, 0): the marker
    frame has x right, y up (towards the marker image's top) and z out of the marker.
    """
    h = size / 2
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


def marker_pose(
    corners_px: np.ndarray,
    K: np.ndarray,
    dist: np.ndarray | None = None,
    size: float = config.MARKER_SIZE,
) -> tuple[np.ndarray, np.ndarray]:
    """Estimate one marker's pose in the camera frame from its corner pixels.

    Args:
        corners_px: (4, 2) corner pixels in OpenCV's order.
        K: 3x3 intrinsic matrix.
        dist: Distortion coefficients, or None for an ideal pinhole.
        size: Marker side in metres.

    Returns:
        ``(rvec (3,), tvec (3,))``: the marker frame in the camera's optical frame (tvec is the
        marker centre).

    Raises:
        InconsistentMarkersError: solvePnP failed on these corners.
    """
    ok, rvec, tvec = cv2.solvePnP(
        marker_object_points(size),
        np.asarray(corners_px, dtype=np.float64).reshape(4, 1, 2),
        np.asarray(K, dtype=np.float64),
        None if dist is None else np.asarray(dist, dtype=np.float64),
        flags=cv2.SOLVEPNP_IPPE_SQUARE,
    )
    if not ok:
        raise InconsistentMarkersError("solvePnP failed for a marker")
    return rvec.reshape(3), tvec.reshape(3)


def marker_corners_camera(
    corners_px: np.ndarray,
    K: np.ndarray,
    dist: np.ndarray | None = None,
    size: float = config.MARKER_SIZE,
) -> np.ndarray:
    """Return a marker's (4, 3) corner positions in the camera's optical frame (OpenCV order)."""
    rvec, tvec = marker_pose(corners_px, K, dist, size)
    R, _ = cv2.Rodrigues(rvec)
    return marker_object_points(size) @ R.T + tvec


def markers_in_world(
    detections: dict[int, np.ndarray],
    K: np.ndarray,
    T_world_cam: np.ndarray,
    dist: np.ndarray | None = None,
) -> dict[int, np.ndarray]:
    """Return each detected marker's centre (3,) in the world frame.

    Args:
        detections: Output of :func:`detect_markers` (id -> (4, 2) corner pixels).
        K: 3x3 intrinsic matrix.
        T_world_cam: 4x4 pose of the optical frame that the localizer believes.
        dist: Distortion coefficients, or None.
    """
    return {
        mid: camera_to_world(marker_pose(c, K, dist)[1], T_world_cam)
        for mid, c in sorted(detections.items())
    }


def marker_corners_in_world(
    detections: dict[int, np.ndarray],
    K: np.ndarray,
    T_world_cam: np.ndarray,
    dist: np.ndarray | None = None,
) -> dict[int, np.ndarray]:
    """Return each detected marker's (4, 3) corners in the world frame (OpenCV order)."""
    return {
        mid: camera_to_world(marker_corners_camera(c, K, dist), T_world_cam)
        for mid, c in sorted(detections.items())
    }
