"""The board's image geometry fitted to the ArUco marker corners one image shows.

The robot's own localization (:func:`twin.perception.localize.localize_board`: one pose per
marker, averaged, a flat board fitted in the world) is built for its high vertical view; from the
low recognition view its per-marker depths are centimetres off (board corners 6 px off at
1920 x 1080, most fits rejected by its height check). :func:`geometry_from_markers` instead fits
the board plane to the corners of every marker found at once: by ``cv2.solvePnP`` through the
camera intrinsics when they are known, else by a plane-to-image homography. ``twin recognize``
uses it when its camera file has no board pose, and the photo sets
(:class:`twin.datagen.photo_set.PhotoSet`) for photos without a recorded camera.
"""

from __future__ import annotations

import numpy as np

from twin import config
from twin.perception.projection import BoardImageGeometry, geometry_from_homography, project_board

__all__ = ["MIN_MARKERS", "FIT_TOLERANCE_PX", "geometry_from_markers", "marker_deviation"]

#: Fewest markers a board fit uses.
MIN_MARKERS = 3
#: Largest rms reprojection error (px at 1920 px width) of a marker fit.
FIT_TOLERANCE_PX = 3.0


def geometry_from_markers(detections: dict[int, np.ndarray], K: np.ndarray | None = None,
                          width: int = 1920) -> BoardImageGeometry:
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
    from twin.errors import InconsistentMarkersError, MarkersNotFoundError
    from twin.perception import markers
    from twin.perception.projection import invert_transform, make_transform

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
    tolerance = FIT_TOLERANCE_PX * width / 1920
    if not np.isfinite(rms) or rms > tolerance:
        raise InconsistentMarkersError(f"the markers fit no flat board of the known size (rms "
                                       f"{rms:.2f} px, more than {tolerance:.2f} px)")
    return geometry


def marker_deviation(detections: dict[int, np.ndarray], geometry: BoardImageGeometry) -> float:
    """Mean distance (px) of detected marker corners from a geometry's markers."""
    return float(np.mean([np.linalg.norm(c - geometry.markers_px[mid], axis=1)
                          for mid, c in detections.items()]))
