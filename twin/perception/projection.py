"""Pinhole projection between the world and a camera image: the one geometry used everywhere.

Camera poses are 4x4 homogeneous transforms ``T_world_cam`` of the camera's OpenCV optical frame
(x right, y down, z forward) in the world frame. Pixel coordinates follow OpenCV: the centre of
the top-left pixel is (0, 0). Lens distortion is not modelled (MuJoCo renders an ideal pinhole).

Localization (:mod:`twin.perception.localize`), synthetic labels and recognition crops all take
their image geometry of the board from :func:`project_board`, so they cannot disagree; code that
works in a camera view (a fitted board seen from the ready or side views) calls
:func:`board_geometry_in_view`, which wraps it with the in-view check.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import chess
import cv2
import numpy as np

from twin import board_geometry, config
from twin.core.transforms import make_transform
from twin.errors import BoardNotInViewError

# MuJoCo cameras look along their -z axis with y up; OpenCV's optical frame looks along +z with
# y down. The two share x, so the change of frame flips y and z.
_FLIP_YZ = np.diag([1.0, -1.0, -1.0])


def T_from_mujoco_camera(cam_xpos: np.ndarray, cam_xmat: np.ndarray) -> np.ndarray:
    """Convert a MuJoCo camera frame to ``T_world_cam`` of its OpenCV optical frame.

    Args:
        cam_xpos: Camera position (3,), e.g. ``data.cam_xpos[i]``.
        cam_xmat: Camera orientation, (3, 3) or MuJoCo's flat row-major (9,) ``data.cam_xmat[i]``
            (columns are the camera axes in the world; the camera looks along -z, y up).

    Returns:
        The 4x4 pose of the OpenCV frame: x the same, y and z flipped.
    """
    R_mj = np.asarray(cam_xmat, dtype=float).reshape(3, 3)
    return make_transform(R_mj @ _FLIP_YZ, cam_xpos)


def mujoco_camera_from_T(T_world_cam: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`T_from_mujoco_camera`.

    Args:
        T_world_cam: 4x4 pose of an OpenCV optical frame.

    Returns:
        ``(xpos (3,), xmat (3, 3))`` of the equivalent MuJoCo camera frame.
    """
    T = np.asarray(T_world_cam, dtype=float)
    return T[:3, 3].copy(), T[:3, :3] @ _FLIP_YZ


def world_to_camera(points_world: np.ndarray, T_world_cam: np.ndarray) -> np.ndarray:
    """Map world points (..., 3) to the camera's optical frame (..., 3)."""
    T = np.asarray(T_world_cam, dtype=float)
    return (np.asarray(points_world, dtype=float) - T[:3, 3]) @ T[:3, :3]


def camera_to_world(points_cam: np.ndarray, T_world_cam: np.ndarray) -> np.ndarray:
    """Map optical-frame points (..., 3) to the world frame (..., 3)."""
    T = np.asarray(T_world_cam, dtype=float)
    return np.asarray(points_cam, dtype=float) @ T[:3, :3].T + T[:3, 3]


def in_front(
    points_world: np.ndarray, T_world_cam: np.ndarray, min_depth: float = 1e-6
) -> np.ndarray:
    """Return a boolean mask (...) of the points that lie in front of the camera."""
    return world_to_camera(points_world, T_world_cam)[..., 2] > min_depth


def project_points(
    points_world: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray
) -> np.ndarray:
    """Project world points to pixel coordinates with an ideal pinhole.

    Args:
        points_world: Array (..., 3) in the world frame.
        K: 3x3 intrinsic matrix (:meth:`twin.config.CameraIntrinsics.matrix`).
        T_world_cam: 4x4 pose of the optical frame.

    Returns:
        Array (..., 2) of pixel coordinates (u right, v down). Points behind the camera get
        meaningless (mirrored) coordinates: check them with :func:`in_front`.
    """
    pc = world_to_camera(points_world, T_world_cam)
    hom = pc @ np.asarray(K, dtype=float).T
    with np.errstate(divide="ignore", invalid="ignore"):
        return hom[..., :2] / hom[..., 2:3]


def pixel_rays(
    pixels: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Return the world rays through pixels.

    Args:
        pixels: Array (..., 2) of pixel coordinates.
        K: 3x3 intrinsic matrix.
        T_world_cam: 4x4 pose of the optical frame.

    Returns:
        ``(origin (3,), directions (..., 3))``: the camera centre and unit ray directions.
    """
    px = np.asarray(pixels, dtype=float)
    hom = np.concatenate([px, np.ones(px.shape[:-1] + (1,))], axis=-1)
    d_cam = hom @ np.linalg.inv(np.asarray(K, dtype=float)).T
    d_world = d_cam @ np.asarray(T_world_cam, dtype=float)[:3, :3].T
    d_world /= np.linalg.norm(d_world, axis=-1, keepdims=True)
    return np.asarray(T_world_cam, dtype=float)[:3, 3].copy(), d_world


def back_project_to_plane(
    pixels: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray, z: float
) -> np.ndarray:
    """Intersect the rays through pixels with the horizontal world plane at height ``z``.

    Returns:
        Array (..., 3) of world points; NaN where the ray is parallel to the plane or meets it
        behind the camera.
    """
    origin, d = pixel_rays(pixels, K, T_world_cam)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (z - origin[2]) / d[..., 2]
    s = np.where(s > 0, s, np.nan)
    return origin + s[..., None] * d


def back_project_to_board(
    pixels: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray, pose: config.BoardPose
) -> np.ndarray:
    """Return the board-frame (x, y) (..., 2) of the board-surface points seen at pixels."""
    world = back_project_to_plane(pixels, K, T_world_cam, pose.z)
    return board_geometry.world_to_board(world, pose)[..., :2]


def top_view_side(size_px: int, margin_px: int = 0) -> int:
    """Return the side in pixels of the top view (playing area plus a margin on each side)."""
    return int(size_px + 2 * margin_px)


@dataclass(frozen=True)
class BoardImageGeometry:
    """The board as one camera sees it, in pixel coordinates.

    Attributes:
        grid_px: (9, 9, 2) grid intersections; ``[i, j]`` is file line i, rank line j, as in
            :func:`twin.board_geometry.grid_points_board`.
        corners_px: (4, 2) outer corners of the playing area: a1, h1, h8, a8.
        squares_px: (64, 4, 2) quadrilateral of each square (python-chess index), its corners in
            the order (a1-side, h1-side, h8-side, a8-side), i.e. board-frame (-x-y, +x-y, +x+y,
            -x+y), the same order as ``corners_px``.
        markers_px: Marker id -> (4, 2) marker corners in OpenCV's aruco order.
        all_in_front: Whether every grid point and marker corner lies in front of the camera.
    """

    grid_px: np.ndarray
    corners_px: np.ndarray
    squares_px: np.ndarray
    markers_px: dict[int, np.ndarray] = field(default_factory=dict)
    all_in_front: bool = True

    def homography_to_top_view(self, size_px: int = 400, margin_px: int = 0) -> np.ndarray:
        """Return the 3x3 homography from this image to a top view of the playing area.

        The top view is seen from White's side, like chesscog's warp: a8 at the top left, h8 top
        right, h1 bottom right, a1 bottom left. The playing-area corners land at ``margin_px`` and
        ``margin_px + size_px`` (chesscog: ``size_px = 400``, ``margin_px = 50``, one square), so
        each square is ``size_px / 8`` pixels wide; the output image has side
        :func:`top_view_side`.

        Args:
            size_px: Side of the playing area in the top view, in pixels.
            margin_px: Margin around the playing area, in pixels.

        Returns:
            The homography for ``cv2.warpPerspective(image, H, (side, side))``.
        """
        m, s = float(margin_px), float(margin_px + size_px)
        dst = np.array([[m, s], [s, s], [s, m], [m, m]], dtype=np.float32)  # a1, h1, h8, a8
        return cv2.getPerspectiveTransform(self.corners_px.astype(np.float32), dst)

    def warp_to_top_view(
        self, image: np.ndarray, size_px: int = 400, margin_px: int = 0
    ) -> np.ndarray:
        """Warp an image of this view to the top view of :meth:`homography_to_top_view`."""
        side = top_view_side(size_px, margin_px)
        H = self.homography_to_top_view(size_px, margin_px)
        return cv2.warpPerspective(image, H, (side, side), flags=cv2.INTER_LINEAR)

    def inside_image(
        self, width: int, height: int, include_markers: bool = False, margin_px: float = 0.0
    ) -> bool:
        """Whether the playing area (and optionally the markers) lies wholly inside the image.

        Args:
            width: Image width in pixels.
            height: Image height in pixels.
            include_markers: Also require every marker corner inside.
            margin_px: Required distance from the image edge.
        """
        if not self.all_in_front:
            return False
        pts = [self.grid_px.reshape(-1, 2)]
        if include_markers:
            pts += list(self.markers_px.values())
        p = np.concatenate(pts)
        lo, hi_u, hi_v = -0.5 + margin_px, width - 0.5 - margin_px, height - 0.5 - margin_px
        return bool(
            np.all(np.isfinite(p))
            and np.all(p[:, 0] >= lo)
            and np.all(p[:, 0] <= hi_u)
            and np.all(p[:, 1] >= lo)
            and np.all(p[:, 1] <= hi_v)
        )

    def squares_outside_image(self, width: int, height: int) -> list[int]:
        """Return the squares (python-chess indices) whose centre lies outside the image.

        A square's centre is the mean of its four corners. Every square counts as outside when
        the board is (partly) behind the camera.
        """
        if not self.all_in_front:
            return list(range(64))
        centres = np.asarray(self.squares_px, dtype=float).mean(axis=1)  # (64, 2)
        inside = (np.all(np.isfinite(centres), axis=1)
                  & (centres[:, 0] >= -0.5) & (centres[:, 0] <= width - 0.5)
                  & (centres[:, 1] >= -0.5) & (centres[:, 1] <= height - 0.5))
        return [int(sq) for sq in np.flatnonzero(~inside)]


def require_squares_in_image(geometry: BoardImageGeometry, width: int, height: int,
                             where: str) -> BoardImageGeometry:
    """Return the geometry if every square's centre lies inside a width x height image.

    A square whose centre is outside the image has no pixels of its own to classify: its crop
    would be black or another square's, and a reading of it garbage.

    Args:
        geometry: The board in the image.
        width, height: The image size in pixels.
        where: Where the geometry came from (``"--corners"``, ``"the camera's board pose"``),
            for the message.

    Raises:
        twin.errors.BoardNotInViewError: The board is behind the camera, or some squares lie
            outside the image (the message counts them and gives the playing-area corners).
    """
    if not geometry.all_in_front:
        raise BoardNotInViewError(f"{where}: the board is (partly) behind the camera")
    outside = geometry.squares_outside_image(width, height)
    if outside:
        names = ", ".join(chess.square_name(sq) for sq in outside[:4])
        more = ", ..." if len(outside) > 4 else ""
        corners = ", ".join(f"{n} ({x:.0f}, {y:.0f})" for n, (x, y) in
                            zip(("a1", "h1", "h8", "a8"), np.asarray(geometry.corners_px, float)))
        raise BoardNotInViewError(
            f"{where}: {len(outside)} of 64 squares ({names}{more}) lie outside the "
            f"{width}x{height} image; the playing-area corners are at {corners} px")
    return geometry


def project_board(fit_or_pose, K: np.ndarray, T_world_cam: np.ndarray,
                  scale: float = 1.0) -> BoardImageGeometry:
    """Project the board's grid, squares and markers into a camera image.

    Args:
        fit_or_pose: A :class:`twin.config.BoardPose`, or anything with a ``pose`` attribute
            holding one (e.g. :class:`twin.perception.localize.BoardFit`).
        K: 3x3 intrinsic matrix.
        T_world_cam: 4x4 pose of the optical frame.
        scale: The board's size as a share of the robot's (a board of 60 mm squares: 1.2),
            the whole print scaled about its centre (the data generator's other boards).

    Returns:
        The board's image geometry.
    """
    pose: config.BoardPose = getattr(fit_or_pose, "pose", fit_or_pose)
    grid_world = board_geometry.board_to_world(board_geometry.grid_points_board() * scale, pose)
    grid_px = project_points(grid_world, K, T_world_cam)
    corners_px = np.stack([grid_px[0, 0], grid_px[8, 0], grid_px[8, 8], grid_px[0, 8]])
    files, ranks = np.meshgrid(np.arange(8), np.arange(8), indexing="xy")
    f, r = files.ravel(), ranks.ravel()  # square index = 8 * rank + file
    squares_px = np.stack(
        [grid_px[f, r], grid_px[f + 1, r], grid_px[f + 1, r + 1], grid_px[f, r + 1]], axis=1
    )
    markers_world = {
        mid: board_geometry.board_to_world(board_geometry.marker_corners_board(mid) * scale, pose)
        for mid in sorted(config.MARKER_IDS.values())
    }
    markers_px = {mid: project_points(p, K, T_world_cam) for mid, p in markers_world.items()}
    front = bool(np.all(in_front(grid_world, T_world_cam))) and all(
        bool(np.all(in_front(p, T_world_cam))) for p in markers_world.values()
    )
    return BoardImageGeometry(
        grid_px=grid_px,
        corners_px=corners_px,
        squares_px=squares_px,
        markers_px=markers_px,
        all_in_front=front,
    )


def board_geometry_in_view(
    fit_or_pose,
    K: np.ndarray | config.CameraIntrinsics,
    T_world_cam: np.ndarray,
    image_size: tuple[int, int] | None = None,
    include_markers: bool = False,
) -> BoardImageGeometry:
    """Return the image-space board geometry of a (fitted) board in one camera view.

    This is the entry point for everything downstream of localization: the board fitted from
    the hover view is projected into the ready or side views, and recognition crops, top-view
    warps and labels all take their square geometry from the result (through
    :func:`project_board`), so there is one geometry everywhere.

    Args:
        fit_or_pose: A :class:`twin.perception.localize.BoardFit` or a
            :class:`twin.config.BoardPose`.
        K: 3x3 intrinsic matrix, or :class:`twin.config.CameraIntrinsics` (which also gives the
            image size).
        T_world_cam: 4x4 pose of the camera's optical frame in the world.
        image_size: ``(width, height)`` of the image; with it (or with intrinsics), the playing
            area must lie wholly inside the image.
        include_markers: Also require the four markers inside the image.

    Returns:
        The board's image geometry.

    Raises:
        twin.errors.BoardNotInViewError: The image size is known and the board is (partly)
            behind the camera or outside the image.
    """
    if isinstance(K, config.CameraIntrinsics):
        if image_size is None:
            image_size = (K.width, K.height)
        K = K.matrix()
    geometry = project_board(fit_or_pose, K, T_world_cam)
    if image_size is not None and not geometry.inside_image(
        int(image_size[0]), int(image_size[1]), include_markers=include_markers
    ):
        raise BoardNotInViewError(
            "the board falls (partly) outside the image of this view"
            if geometry.all_in_front
            else "the board is (partly) behind the camera of this view"
        )
    return geometry


def geometry_from_homography(H: np.ndarray) -> BoardImageGeometry:
    """Return the board geometry of a board-plane (x, y) -> pixel homography.

    Grid, squares and markers are mapped as :func:`project_board` projects them; for an ideal
    pinhole camera the two agree exactly (the board is a plane).
    """
    H = np.asarray(H, dtype=np.float64)

    def apply(points: np.ndarray) -> np.ndarray:
        pts = np.asarray(points, np.float64)[..., :2]
        return cv2.perspectiveTransform(pts.reshape(-1, 1, 2), H).reshape(pts.shape)

    grid_px = apply(board_geometry.grid_points_board())
    corners_px = np.stack([grid_px[0, 0], grid_px[8, 0], grid_px[8, 8], grid_px[0, 8]])
    files, ranks = np.meshgrid(np.arange(8), np.arange(8), indexing="xy")
    f, r = files.ravel(), ranks.ravel()
    squares_px = np.stack(
        [grid_px[f, r], grid_px[f + 1, r], grid_px[f + 1, r + 1], grid_px[f, r + 1]], axis=1
    )
    markers_px = {mid: apply(board_geometry.marker_corners_board(mid))
                  for mid in sorted(config.MARKER_IDS.values())}
    return BoardImageGeometry(grid_px=grid_px, corners_px=corners_px, squares_px=squares_px,
                              markers_px=markers_px, all_in_front=True)


def geometry_from_corners(corners_px: np.ndarray) -> BoardImageGeometry:
    """Return the board geometry of an image from its four labelled playing-area corners.

    For photos with no known camera (a user's own set labelled by hand, chesscog's labels): the
    grid and squares follow from the homography of the board plane through the corners.

    Args:
        corners_px: (4, 2) pixel corners of the playing area in the order a1, h1, h8, a8.

    Raises:
        ValueError: Not four finite points, or three of them on a line.
    """
    corners = np.asarray(corners_px, dtype=np.float64)
    if corners.shape != (4, 2) or not np.all(np.isfinite(corners)):
        raise ValueError(f"corners must be four (x, y) pixel points a1, h1, h8, a8, got "
                         f"shape {corners.shape}")
    board = board_geometry.playing_area_corners_board().astype(np.float64)
    H, _ = cv2.findHomography(board, corners)
    if H is None or abs(np.linalg.det(H)) < 1e-12:
        raise ValueError("the four corners do not span a board (three on a line?)")
    return replace(geometry_from_homography(H), corners_px=corners.copy())
