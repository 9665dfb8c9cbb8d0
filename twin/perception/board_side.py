"""Recognition from any side of the board: which side the camera stands on, and the board turned.

The crops of :mod:`twin.perception.crops` are chesscog's: cut from a top view seen from White's
side, a piece's crop reaching up the image (towards rank 8) as a standing piece leans away from a
camera on White's side. A photo from Black's side, or from the h-file's, shows the pieces leaning
another way. The recognizer therefore finds the board edge nearest the camera (the one lowest in
the image: :func:`near_side`), cuts the crops from the board *turned* so that this edge plays
rank 1 (:func:`turned`), and maps every square back (:func:`turned_squares`): the placement it
returns is always in the board's own squares. For the robot's own views, which stand on White's
side, nothing is turned.
"""

from __future__ import annotations

import numpy as np

from twin.perception.projection import BoardImageGeometry, geometry_from_corners

__all__ = ["SIDES", "as_seen", "near_side", "turned", "turned_squares"]

#: The sides, in the order of :func:`near_side`'s answer: the edge of rank 1 (White's side),
#: of the h-file, of rank 8 (Black's side), of the a-file.
SIDES = ("white", "h-file", "black", "a-file")


def near_side(geometry: BoardImageGeometry) -> int:
    """Return which board edge is nearest the camera: 0 rank 1, 1 the h-file, 2 rank 8, 3 the
    a-file (the edge whose midpoint lies lowest in the image)."""
    c = np.asarray(geometry.corners_px, float)  # a1, h1, h8, a8
    mid_y = [(c[i, 1] + c[(i + 1) % 4, 1]) / 2 for i in range(4)]
    return int(np.argmax(mid_y))


def turned(geometry: BoardImageGeometry, side: int) -> BoardImageGeometry:
    """Return the geometry of the board turned so that edge ``side`` is rank 1's (0: itself)."""
    if side % 4 == 0:
        return geometry
    return geometry_from_corners(np.roll(np.asarray(geometry.corners_px, float), -side, axis=0))


def turned_squares(geometry: BoardImageGeometry, turned_geometry: BoardImageGeometry) -> np.ndarray:
    """Return ``index`` with ``index[square]`` = the turned board's square over ``square``.

    Matched by the squares' centres in the image, so that it holds for any turn.
    """
    own = np.asarray(geometry.squares_px, float).mean(axis=1)
    other = np.asarray(turned_geometry.squares_px, float).mean(axis=1)
    distance = np.linalg.norm(own[:, None, :] - other[None, :, :], axis=2)
    index = distance.argmin(axis=1)
    if len(set(index.tolist())) != 64:
        raise ValueError("the turned board's squares do not cover the board's one to one")
    return index


def as_seen(geometry: BoardImageGeometry, any_side: bool = True
            ) -> tuple[BoardImageGeometry, np.ndarray]:
    """Return the geometry the crops are cut from and ``at`` (``at[square]``: the square of that
    geometry over ``square``): the board turned so that its edge nearest the camera is rank 1's
    (``any_side``), else the board as labelled (``at`` the identity)."""
    side = near_side(geometry) if any_side else 0
    if side == 0:
        return geometry, np.arange(64)
    view = turned(geometry, side)
    return view, turned_squares(geometry, view)

