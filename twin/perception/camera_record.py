"""Camera records: the intrinsics, the camera's pose and the board's pose of one photo.

A record is the JSON object ``twin render --camera-out`` writes and a data set's ``cameras.json``
holds per photo: ``K`` (3 x 3), ``T_world_cam`` (4 x 4, camera to world, OpenCV axes),
optionally ``width`` and ``height`` (px) and ``board_pose`` (``{x, y, yaw, z}`` or
``[x, y, yaw(, z)]``, m and rad). ``twin recognize`` and the photo sets
(:class:`twin.perception.photo_set.PhotoSet`) read records with these functions, so a file that one
reads the other reads too.

:func:`read_camera_file` finds the record in the three files that hold one: a record itself, a
chesscog export's label JSON (``twin datagen export --format chesscog``: the record under its
``twin`` key) and a ``cameras.json`` (photo name -> record), whose entry is named with
``FILE#NAME``, a ``photo_name`` or, failing both, the image's own file name.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from twin import config
from twin.errors import CameraRecordError

__all__ = ["camera_matrices", "board_pose", "read_camera_file", "record_of"]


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


def _is_record(values) -> bool:
    return isinstance(values, dict) and "K" in values


def record_of(values, where: str, photo_name: str | None = None) -> dict:
    """Return the camera record held by a camera file's JSON content.

    Args:
        values: The parsed JSON: a record (``K``, ...), a chesscog export label (the record
            under ``twin``) or a ``cameras.json`` mapping of photo names to records.
        where: The file, for error messages.
        photo_name: The entry of a ``cameras.json`` (refused for the other two, which hold one).

    Raises:
        CameraRecordError: No record; a ``cameras.json`` without that entry or without a name
            (the message lists the names it holds).
    """
    single = values if _is_record(values) else (
        values["twin"] if isinstance(values, dict) and _is_record(values.get("twin")) else None)
    if single is not None:
        if photo_name is not None:
            raise CameraRecordError(f"{where} holds one camera, not a cameras.json: it has no "
                                    f"entry {photo_name!r} to choose")
        return single
    if isinstance(values, dict) and values and all(_is_record(v) for v in values.values()):
        names = sorted(values)
        shown = ", ".join(names[:5]) + (f" and {len(names) - 5} more" if len(names) > 5 else "")
        if photo_name is None:
            raise CameraRecordError(f"{where} holds the cameras of {len(names)} photos: name one "
                                    f"with FILE#NAME or --photo-name ({shown})")
        if photo_name not in values:
            raise CameraRecordError(f"{where} has no camera for {photo_name!r}: it holds {shown}")
        return values[photo_name]
    raise CameraRecordError(f"{where} holds no camera: expected K (and T_world_cam), a chesscog "
                            f"export label with a twin key, or a cameras.json of photo names")


def read_camera_file(spec: str | os.PathLike, photo_name: str | None = None,
                     image_name: str | None = None) -> dict:
    """Read the camera record of a camera file (see the module docstring).

    Args:
        spec: The file, or ``FILE#NAME`` for one entry of a ``cameras.json`` (a file whose own
            name holds ``#`` is taken whole when it exists).
        photo_name: The entry of a ``cameras.json`` (not with ``FILE#NAME``).
        image_name: The image's file name: the entry of a ``cameras.json`` when neither of the
            others names one and the file holds it.

    Raises:
        CameraRecordError: A missing or unreadable file, two names, no such entry, no record.
    """
    spec = str(spec)
    path, name = Path(spec), None
    if not path.is_file() and "#" in spec:
        head, _, name = spec.rpartition("#")
        path = Path(head)
        if photo_name is not None and photo_name != name:
            raise CameraRecordError(f"--camera {spec} names the photo {name!r} and --photo-name "
                                    f"{photo_name!r}: give one")
    name = name or photo_name
    try:
        values = json.loads(path.read_text())
    except FileNotFoundError:
        raise CameraRecordError(f"camera file not found: {path}") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise CameraRecordError(f"camera file {path} is not readable JSON: {exc}") from None
    if (name is None and image_name is not None and isinstance(values, dict)
            and not _is_record(values) and _is_record(values.get(image_name))):
        name = image_name
    return record_of(values, str(path), name)
