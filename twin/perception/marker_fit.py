"""The board's image geometry fitted to the ArUco marker corners one image shows.

The robot's own localization (:func:`twin.perception.localize.localize_board`: one pose per
marker, averaged, a flat board fitted in the world) is built for its high vertical view; from the
low recognition view its per-marker depths are centimetres off (board corners 6 px off at
1920 x 1080, most fits rejected by its height check). :func:`geometry_from_markers` instead fits
the board plane to the corners of every marker found at once: by ``cv2.solvePnP`` through the
camera intrinsics when they are known, else by a plane-to-image homography. ``twin recognize``
uses it when its camera file has no board pose, and the photo sets
(:class:`twin.perception.photo_set.PhotoSet`) for photos without a recorded camera.

A set of photos taken from one pose of one board that does not move (as the robot takes them)
is fitted once: :func:`collect_set_detections` gathers the markers of up to
:data:`MARKER_CAPTURES` photos per marker, :func:`fit_set` fits the board to each marker's median
corners and refits without the photos that disagree. :func:`detect_photo_markers` and
:func:`fit_photo` are the detection and the fit of one photo, their errors naming it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from twin import config
from twin.perception.projection import BoardImageGeometry, geometry_from_homography, project_board

__all__ = ["MIN_MARKERS", "FIT_TOLERANCE_PX", "MARKER_CAPTURES", "SET_TOLERANCE_PX",
           "geometry_from_markers", "marker_deviation", "detect_photo_markers", "fit_photo",
           "collect_set_detections", "set_tolerance", "fit_set"]

#: Fewest markers a board fit uses.
MIN_MARKERS = 3
#: Largest rms reprojection error (px at 1920 px width) of a marker fit.
FIT_TOLERANCE_PX = 3.0
#: Photos each marker is taken from when one pose serves all photos (the robot averages 5).
MARKER_CAPTURES = 5
#: Largest mean distance (px at 1920 px width) of a photo's markers from the set's fitted board.
SET_TOLERANCE_PX = 3.0


def geometry_from_markers(detections: dict[int, np.ndarray], K: np.ndarray | None = None,
                          width: int = config.CAMERA_WIDTH) -> BoardImageGeometry:
    """Fit the board plane to detected marker corners and return its image geometry.

    Args:
        detections: Marker id -> (4, 2) corner pixels (:func:`twin.perception.markers.detect_markers`).
        K: Camera intrinsics: the board's pose is solved by ``cv2.solvePnP`` (planar IPPE, then
            Levenberg-Marquardt) and projected by :func:`project_board`; None: a homography of
            the board plane (exact for an ideal pinhole, no intrinsics needed).
        width: Image width (px), which scales :data:`FIT_TOLERANCE_PX`.

    Raises:
        twin.errors.MarkersNotFoundError: Fewer than :data:`MIN_MARKERS` markers.
        twin.errors.InconsistentMarkersError: The fit leaves a reprojection error above
            :data:`FIT_TOLERANCE_PX` (scaled to the width).
    """
    import cv2

    from twin import board_geometry
    from twin.core.transforms import invert_transform, make_transform
    from twin.errors import InconsistentMarkersError, MarkersNotFoundError
    from twin.perception import markers

    ids = [mid for mid in markers.BOARD_MARKER_IDS if mid in detections]
    if len(ids) < MIN_MARKERS:
        corner = {mid: c for c, mid in config.MARKER_IDS.items()}
        missing = ", ".join(f"{mid} ({corner[mid]})" for mid in markers.BOARD_MARKER_IDS
                            if mid not in detections)
        raise MarkersNotFoundError(f"board markers not found: id {missing} (the fit needs "
                                   f"{MIN_MARKERS} of the 4)")
    obj = np.concatenate([board_geometry.marker_corners_board(mid) for mid in ids])
    img = np.concatenate([np.asarray(detections[mid], float).reshape(4, 2) for mid in ids])
    if K is not None:
        K = np.asarray(K, float)
        ok, rvec, tvec = cv2.solvePnP(obj, img, K, None, flags=cv2.SOLVEPNP_IPPE)
        if not ok:
            raise InconsistentMarkersError("solvePnP failed on the marker corners")
        rvec, tvec = cv2.solvePnPRefineLM(obj, img, K, None, rvec, tvec)
        T_cam_board = make_transform(cv2.Rodrigues(rvec)[0], tvec.ravel())
        # The board frame as the world (board pose zero): the camera's pose in it.
        geometry = project_board(config.BoardPose(x=0.0, y=0.0, yaw=0.0, z=0.0), K,
                                 invert_transform(T_cam_board))
    else:
        H, _ = cv2.findHomography(obj[:, :2], img, 0)
        if H is None:
            raise InconsistentMarkersError("no homography fits the marker corners")
        geometry = geometry_from_homography(H)
    fitted = np.concatenate([geometry.markers_px[mid] for mid in ids])
    rms = float(np.sqrt(np.mean(np.sum((fitted - img) ** 2, axis=1))))
    tolerance = FIT_TOLERANCE_PX * width / config.CAMERA_WIDTH
    if not np.isfinite(rms) or rms > tolerance:
        raise InconsistentMarkersError(f"the markers fit no flat board of the known size (rms "
                                       f"{rms:.2f} px, more than {tolerance:.2f} px)")
    return geometry


def marker_deviation(detections: dict[int, np.ndarray], geometry: BoardImageGeometry) -> float:
    """Mean distance (px) of detected marker corners from a geometry's markers."""
    return float(np.mean([np.linalg.norm(c - geometry.markers_px[mid], axis=1)
                          for mid, c in detections.items()]))


def detect_photo_markers(image: np.ndarray, where: str) -> dict[int, np.ndarray]:
    """Detect the board's markers in a photo (:func:`twin.perception.markers.detect_markers`).

    Raises:
        twin.errors.TwinError: The detector's errors, their message prefixed with ``where``.
    """
    from twin.errors import TwinError
    from twin.perception import markers

    try:
        return markers.detect_markers(image)
    except TwinError as exc:
        raise type(exc)(f"{where}: {exc}") from None


def fit_photo(detections: dict[int, np.ndarray], K: np.ndarray | None, width: int,
              where: str) -> BoardImageGeometry:
    """:func:`geometry_from_markers` of one photo, its errors prefixed with ``where``."""
    from twin.errors import TwinError

    try:
        return geometry_from_markers(detections, K, width)
    except TwinError as exc:
        raise type(exc)(f"{where}: {exc}") from None


def collect_set_detections(names: Sequence[str], detect: Callable[[str], dict[int, np.ndarray]],
                           captures: int = MARKER_CAPTURES) -> dict[str, dict[int, np.ndarray]]:
    """Detect the markers of photos in order until every board marker was seen ``captures``
    times (or the photos run out); return photo name -> its detections."""
    from twin.perception import markers

    seen: dict[int, int] = dict.fromkeys(markers.BOARD_MARKER_IDS, 0)
    found: dict[str, dict[int, np.ndarray]] = {}
    for name in names:
        found[name] = detect(name)
        for mid in found[name]:
            seen[mid] += 1
        if min(seen.values()) >= captures:
            break
    return found


def set_tolerance(width: int) -> float:
    """Return :data:`SET_TOLERANCE_PX` scaled to an image width (px)."""
    return SET_TOLERANCE_PX * width / config.CAMERA_WIDTH


def fit_set(found: dict[str, dict[int, np.ndarray]], K: np.ndarray | None, width: int,
            where: str) -> BoardImageGeometry:
    """Fit one board to the markers of several photos of one pose (:func:`collect_set_detections`).

    Each marker's corners are the median over the photos that show it; the photos whose markers
    lie more than :func:`set_tolerance` from the fitted board (a moved camera or board among
    them) are left out and the board fitted again.

    Raises:
        twin.errors.MarkersNotFoundError, twin.errors.InconsistentMarkersError: The fit's
            errors, the message prefixed with ``where`` and the number of photos.
    """
    from twin.errors import TwinError

    tolerance = set_tolerance(width)

    def fit(photos: list[str]) -> BoardImageGeometry:
        stacks: dict[int, list[np.ndarray]] = {}
        for photo in photos:
            for mid, corners in found[photo].items():
                stacks.setdefault(mid, []).append(corners)
        median = {mid: np.median(np.stack(v), axis=0) for mid, v in stacks.items()}
        try:
            return geometry_from_markers(median, K, width)
        except TwinError as exc:
            raise type(exc)(f"{where}: fitting the board to the markers of "
                            f"{len(found)} photos ({len(photos)} show any): {exc}"
                            ) from None

    photos = [n for n, d in found.items() if d]
    geometry = fit(photos)
    # Refit without the photos that disagree (a moved camera or board among them).
    agree = [n for n in photos if marker_deviation(found[n], geometry) <= tolerance]
    if agree and len(agree) < len(photos):
        geometry = fit(agree)
    return geometry
