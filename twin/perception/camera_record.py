"""Camera records: the intrinsics, the camera's pose and the board's pose of one photo.

A record is the JSON object ``twin render --camera-out`` writes and a data set's ``cameras.json``
holds per photo: ``K`` (3 x 3), ``T_world_cam`` (4 x 4, camera to world, OpenCV axes),
optionally ``width`` and ``height`` (px) and ``board_pose`` (``{x, y, yaw, z}`` or
``[x, y, yaw(, z)]``, m and rad). ``twin recognize`` and the photo sets
(:class:`twin.perception.photo_set.PhotoSet`) read records with these functions, so a file that one
reads the other reads too.
"""

from __future__ import annotations

import numpy as np

from twin import config
from twin.errors import CameraRecordError

__all__ = ["camera_matrices", "board_pose"]


def camera_matrices(values, where: str, need_T: bool = True
                    ) -> tuple[np.ndarray, np.ndarray | None, tuple[int, int] | None]:
    """Return (K, T_world_cam or None, (width, height) or None) of a camera record.

    Args:
        values: The record (``K``; ``T_world_cam``; optionally ``width`` and ``height``).
        where: Where it came from, for the error message.
        need_T: Whether ``T_world_cam`` is required.

    Raises:
        CameraRecordError: A missing or malformed field, named with ``where``.
    """
    if not isinstance(values, dict):
        raise CameraRecordError(f"{where}: a camera must be an object with K (and T_world_cam)")
    try:
        K = np.asarray(values["K"], dtype=float)
        T = np.asarray(values["T_world_cam"], dtype=float) if (need_T or "T_world_cam" in values) \
            else None
    except KeyError as exc:
        raise CameraRecordError(f"{where}: the camera has no {exc.args[0]}") from None
    except (TypeError, ValueError):
        raise CameraRecordError(f"{where}: K and T_world_cam must be numbers") from None
    if K.shape != (3, 3) or not np.all(np.isfinite(K)):
        raise CameraRecordError(f"{where}: K must be a finite 3x3 matrix, got shape {K.shape}")
    if T is not None and (T.shape != (4, 4) or not np.all(np.isfinite(T))):
        raise CameraRecordError(f"{where}: T_world_cam must be a finite 4x4 matrix, got shape "
                            f"{T.shape}")
    size = None
    if "width" in values and "height" in values:
        try:
            size = (int(values["width"]), int(values["height"]))
        except (TypeError, ValueError):
            raise CameraRecordError(f"{where}: width and height must be whole numbers") from None
    return K, T, size


def board_pose(values, where: str) -> config.BoardPose:
    """Return the board pose of a record: ``{x, y, yaw, z}`` or ``[x, y, yaw(, z)]`` (m, rad).

    Raises:
        CameraRecordError: Anything else, named with ``where``.
    """
    try:
        if isinstance(values, dict):
            return config.BoardPose(x=float(values["x"]), y=float(values["y"]),
                                    yaw=float(values["yaw"]), z=float(values["z"]))
        x, y, yaw, *z = (float(v) for v in values)
        if len(z) > 1:
            raise ValueError
        return config.BoardPose(x=x, y=y, yaw=yaw, **({"z": z[0]} if z else {}))
    except (KeyError, TypeError, ValueError):
        raise CameraRecordError(f"{where}: board_pose must hold x, y, yaw, z (m, rad)") from None
