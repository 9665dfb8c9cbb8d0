"""A folder of board photos as classifier crops: a rendered real set, or real photos.

:class:`PhotoSet` reads a folder that :mod:`twin.datagen.real_set` rendered, or a user's own
photos of the real board in the same layout, and cuts the classifiers' crops with
:mod:`twin.perception.crops` (the functions the synthetic training data and recognition use):

* **kind** ``"piece-square"``: photos named ``img_C{c}_R{r}_r{k}.png``; every label comes from
  the name (:func:`twin.core.piece_square_protocol.label_for_image`);
* **kind** ``"game"``: ``positions.json`` maps each photo name to its FEN.

The kind is the manifest's (``manifest.json`` of a rendered folder); otherwise ``"game"`` if the
folder has ``positions.json``, else ``"piece-square"`` if it has photos named by the protocol.

**Board geometry of a photo**, in this order:

1. ``cameras.json`` (photo name -> ``K``, ``T_world_cam``, ``board_pose``, as rendered): the
   board is projected through the recorded camera (:func:`twin.perception.projection.project_board`);
2. the board's ArUco markers (:func:`twin.perception.markers.detect_markers`): the board plane
   is fitted to the corners of every marker found
   (:func:`twin.perception.marker_fit.geometry_from_markers`, at least three of the four), by
   ``cv2.solvePnP`` through the camera intrinsics ``K`` when a camera is known (the ``camera``
   argument, or ``camera.json`` in the folder), else by a plane-to-image homography, and the
   grid is projected with :func:`~twin.perception.projection.project_board`'s geometry. By
   default (``markers="set"``) the photos are taken as the robot takes them, from one pose of
   one board that does not move: each marker's corners are the median over up to
   :data:`~twin.perception.marker_fit.MARKER_CAPTURES` photos that show it (pieces hide far
   markers in some photos), the board is fitted once (:func:`twin.perception.marker_fit.fit_set`),
   and each photo's own markers must agree with it; ``markers="image"`` fits every photo on its
   own;
3. otherwise a clear error naming the photo: :class:`twin.errors.MarkersNotFoundError`
   (too few markers), :class:`PhotoSetError` (a photo that disagrees with the set's board).

Why a joint fit of all corners and not the robot's own localization: see
:mod:`twin.perception.marker_fit`. Camera records are read by :mod:`twin.perception.camera_record`.
This module only orchestrates: names and labels, the order of the geometry sources, the crops.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import chess
import numpy as np

from twin import config
from twin.core import piece_square_protocol as protocol
from twin.core.piece_square_protocol import SubImage
from twin.errors import CameraRecordError
from twin.perception import camera_record
from twin.perception import crops as _crops
from twin.perception import marker_fit
from twin.perception.errors import PhotoSetError
from twin.perception.marker_fit import marker_deviation
from twin.perception.projection import BoardImageGeometry, project_board

__all__ = ["PhotoSet", "PhotoSetError", "TASKS", "CAMERA_FILE"]

#: The two classifier tasks and their crop shapes (H, W, 3).
TASKS = {"occupancy": (_crops.OCCUPANCY_CROP_PX, _crops.OCCUPANCY_CROP_PX, 3),
         "piece": (_crops.PIECE_CROP_SIZE[1], _crops.PIECE_CROP_SIZE[0], 3)}
#: A folder's camera shared by all photos (``K`` and ``T_world_cam``).
CAMERA_FILE = "camera.json"
_CAMERAS = "cameras.json"
_POSITIONS = "positions.json"
_MANIFEST = "manifest.json"
_KINDS = ("piece-square", "game")


def _camera_matrices(values, where: str, need_T: bool = True):
    """:func:`twin.perception.camera_record.camera_matrices`, its errors as :class:`PhotoSetError`."""
    try:
        return camera_record.camera_matrices(values, where, need_T)
    except CameraRecordError as exc:
        raise PhotoSetError(str(exc)) from None


def _board_pose(values, where: str) -> config.BoardPose:
    """:func:`twin.perception.camera_record.board_pose`, its errors as :class:`PhotoSetError`."""
    try:
        return camera_record.board_pose(values, where)
    except CameraRecordError as exc:
        raise PhotoSetError(str(exc)) from None


def _read_json(path: Path, what: str):
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise PhotoSetError(f"cannot read {what} {path}: {exc}") from None


class PhotoSet:
    """A folder of board photos: names, labels, board geometry and crops.

    Args:
        folder: The folder.
        camera: The camera of the photos without a ``cameras.json`` entry, for the marker fit:
            a path to a JSON file or a dict with ``K`` (3x3, OpenCV pixel convention; optional
            ``T_world_cam``, ``width``, ``height``). Default: the folder's ``camera.json``, if
            any; without a camera the board is fitted by a homography.
        markers: ``"set"`` (default): the photos share one camera pose and board placement, the
            board is fitted once from the markers of several photos; ``"image"``: each photo
            is fitted on its own (see the module docstring).

    Raises:
        PhotoSetError: Not a folder, no photos of either kind, unreadable labels or cameras.
    """

    def __init__(self, folder: str | os.PathLike, camera: str | os.PathLike | dict | None = None,
                 *, markers: str = "set"):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise PhotoSetError(f"photo folder not found: {self.folder}")
        if markers not in ("set", "image"):
            raise PhotoSetError(f"markers must be 'set' or 'image', got {markers!r}")
        self.markers = markers
        self._positions: dict[str, str] | None = None
        self.kind = self._find_kind()
        self._cameras = self._read_cameras()
        self._camera = self._read_camera(camera)
        self._geometry: dict[str, BoardImageGeometry] = {}
        self._set_geometry: BoardImageGeometry | None = None
        self._detections: dict[str, dict[int, np.ndarray]] = {}
        self._boards: dict[str, chess.BaseBoard] = {}

    def __repr__(self) -> str:
        return f"PhotoSet({str(self.folder)!r}, kind={self.kind!r})"

    # -- what the folder holds ---------------------------------------------------------------
    def _find_kind(self) -> str:
        kind = None
        manifest = self.folder / _MANIFEST
        if manifest.is_file():
            values = _read_json(manifest, "manifest")
            if isinstance(values, dict) and values.get("kind") in _KINDS:
                kind = values["kind"]
        if kind is None:
            if (self.folder / _POSITIONS).is_file():
                kind = "game"
            elif self._protocol_names():
                kind = "piece-square"
            else:
                raise PhotoSetError(
                    f"{self.folder} holds neither piece-square photos (img_C<c>_R<r>_r<k>.png) "
                    f"nor a {_POSITIONS} (game set)")
        if kind == "game":
            self._positions = self._read_positions()
        return kind

    def _protocol_names(self) -> list[str]:
        names = []
        for entry in os.listdir(self.folder):
            try:
                protocol.parse_image_name(entry)
            except protocol.ImageNameError:
                continue
            if (self.folder / entry).is_file():
                names.append(entry)
        return sorted(names)

    def _read_positions(self) -> dict[str, str]:
        path = self.folder / _POSITIONS
        if not path.is_file():
            raise PhotoSetError(f"{self.folder} is a game set but has no {_POSITIONS}")
        values = _read_json(path, "positions")
        if not isinstance(values, dict) or not values:
            raise PhotoSetError(f"{path} must map photo names to FENs")
        out = {}
        for name, fen in values.items():
            if not isinstance(fen, str):
                raise PhotoSetError(f"{path}: the FEN of {name!r} is not a string")
            try:
                chess.BaseBoard(fen.split()[0] if fen.strip() else "")
            except (ValueError, IndexError):
                raise PhotoSetError(f"{path}: {name!r} has an invalid FEN {fen!r}") from None
            if Path(name).name != name:
                raise PhotoSetError(f"{path}: {name!r} is not a file name in the folder")
            out[name] = fen
        return out

    def _read_cameras(self) -> dict[str, dict]:
        path = self.folder / _CAMERAS
        if not path.is_file():
            return {}
        values = _read_json(path, "cameras")
        if not isinstance(values, dict):
            raise PhotoSetError(f"{path} must map photo names to camera records")
        return values

    def _read_camera(self, camera) -> tuple[np.ndarray, np.ndarray | None,
                                           tuple[int, int] | None] | None:
        if camera is None:
            path = self.folder / CAMERA_FILE
            if not path.is_file():
                return None
            return _camera_matrices(_read_json(path, "camera"), str(path), need_T=False)
        if isinstance(camera, dict):
            return _camera_matrices(camera, "camera argument", need_T=False)
        path = Path(camera)
        return _camera_matrices(_read_json(path, "camera"), str(path), need_T=False)

    def image_names(self) -> list[str]:
        """Return the names of the labelled photos present in the folder, sorted."""
        if self.kind == "piece-square":
            return self._protocol_names()
        return sorted(n for n in self._positions if (self.folder / n).is_file())

    def available(self, subimages: Iterable[SubImage]) -> list[SubImage]:
        """Return the sub-images whose photo is present (in their order)."""
        present = set(self.image_names())
        return [s for s in subimages if s.image_name in present]

    # -- labels ------------------------------------------------------------------------------
    def board(self, name: str) -> chess.BaseBoard:
        """Return the placement a photo shows (from its name or ``positions.json``).

        Raises:
            PhotoSetError: A name that is not a photo of this set.
        """
        if name not in self._boards:
            if self.kind == "piece-square":
                try:
                    fen, _ = protocol.label_for_image(name)
                except protocol.ImageNameError as exc:
                    raise PhotoSetError(f"{self.folder}: {exc}") from None
            else:
                if name not in self._positions:
                    raise PhotoSetError(f"{self.folder}: {name!r} is not in {_POSITIONS}")
                fen = self._positions[name]
            self._boards[name] = chess.BaseBoard(fen.split()[0])
        return self._boards[name]

    def labels(self, subimages: Sequence[SubImage], task: str) -> list:
        """Return each sub-image's label from the folder's own labels.

        ``"occupancy"``: 0 empty, 1 occupied; ``"piece"``: the FEN symbol (``"N"``, ``"q"``).

        Raises:
            PhotoSetError: Unknown task; a sub-image whose ``piece`` disagrees with the
                folder's label; a piece label asked for an empty square.
        """
        self._check_task(task)
        out = []
        for sub in subimages:
            piece = self.board(sub.image_name).piece_at(sub.square)
            if piece != sub.piece:
                raise PhotoSetError(
                    f"{sub.image_name} {chess.square_name(sub.square)}: the sub-image says "
                    f"{_symbol(sub.piece)}, the photo's label says {_symbol(piece)}")
            if task == "occupancy":
                out.append(int(piece is not None))
            elif piece is None:
                raise PhotoSetError(f"{sub.image_name} {chess.square_name(sub.square)} is empty: "
                                    "no piece label")
            else:
                out.append(piece.symbol())
        return out

    def game_subimages(self) -> list[SubImage]:
        """Return the game set's test sub-images, unshifted: each (piece, square) pair at its
        first occurrence (in ``positions.json`` order, i.e. by game and ply), and each empty
        square at its first occurrence (for the occupancy task; ``piece`` None). Each position
        is scanned a1..h8.

        The list covers every position of ``positions.json``; :meth:`available` keeps those
        whose photo is present.

        Raises:
            PhotoSetError: Not a game set.
        """
        if self.kind != "game":
            raise PhotoSetError(f"{self.folder} is a {self.kind} set: game_subimages needs a game "
                                "set (use the protocol's subset_d / subset_r / subset_s)")
        seen: set[tuple[str | None, int]] = set()
        out = []
        for name in self._positions:
            board = self.board(name)
            for square in chess.SQUARES:
                piece = board.piece_at(square)
                key = (_symbol(piece) if piece else None, square)
                if key not in seen:
                    seen.add(key)
                    out.append(SubImage(name, square, piece))
        return out

    # -- geometry ----------------------------------------------------------------------------
    def _path(self, name: str) -> Path:
        self.board(name)  # a photo of this set
        path = self.folder / name
        if not path.is_file():
            raise PhotoSetError(f"{self.folder}: photo {name} is missing (use available())")
        return path

    def image(self, name: str) -> np.ndarray:
        """Load a photo as (H, W, 3) uint8 RGB.

        Raises:
            PhotoSetError: Missing or unreadable.
        """
        import cv2

        path = self._path(name)
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if bgr is None:
            raise PhotoSetError(f"cannot read the photo {path} (not an image?)")
        return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)

    def geometry(self, name: str, image: np.ndarray | None = None) -> BoardImageGeometry:
        """Return the board geometry of a photo (see the module docstring; cached).

        Args:
            name: The photo.
            image: The photo (RGB), if already loaded (for the marker fit).

        Raises:
            PhotoSetError: A missing photo, a camera record that does not fit the photo, a photo
                that disagrees with the set's board.
            twin.errors.MarkersNotFoundError, twin.errors.InconsistentMarkersError: The markers
                do not give the board (the message names the photo or the folder).
        """
        if name in self._geometry:
            return self._geometry[name]
        self._path(name)
        record = self._cameras.get(name)
        if record is not None:
            where = f"{self.folder / _CAMERAS} [{name}]"
            K, T, size = _camera_matrices(record, where)
            if "board_pose" not in record:
                raise PhotoSetError(f"{where}: the record has no board_pose")
            self._check_size(name, size, image)
            geometry = project_board(_board_pose(record["board_pose"], where), K, T)
        else:
            K, size = (None, None) if self._camera is None else (self._camera[0], self._camera[2])
            image = self._check_size(name, size, image, load=True)
            if self.markers == "set":
                geometry = self._fit_set(name, K, image)
            else:
                geometry = self._fit_image(name, K, image)
        self._geometry[name] = geometry
        return geometry

    def _check_size(self, name: str, size: tuple[int, int] | None, image: np.ndarray | None,
                    load: bool = False) -> np.ndarray | None:
        """Raise unless the photo has the camera's size; return the photo (loaded if asked)."""
        if image is None and load:
            image = self.image(name)
        if size is None:
            return image
        if image is not None:
            h, w = image.shape[:2]
        else:
            h, w = _png_size(self.folder / name) or self.image(name).shape[:2]
        if (w, h) != tuple(size):
            raise PhotoSetError(f"{name} is {w}x{h} px but its camera is for {size[0]}x{size[1]}")
        return image

    def _detect(self, name: str, image: np.ndarray | None = None) -> dict[int, np.ndarray]:
        """The photo's markers (cached; :func:`twin.perception.marker_fit.detect_photo_markers`)."""
        if name not in self._detections:
            image = self.image(name) if image is None else image
            self._detections[name] = marker_fit.detect_photo_markers(image,
                                                                     str(self.folder / name))
        return self._detections[name]

    def _fit_image(self, name: str, K, image: np.ndarray) -> BoardImageGeometry:
        return marker_fit.fit_photo(self._detect(name, image), K, image.shape[1],
                                    str(self.folder / name))

    def _fit_set(self, name: str, K, image: np.ndarray) -> BoardImageGeometry:
        """The set's board, fitted once from the markers of several photos
        (:func:`twin.perception.marker_fit.fit_set`); checked against the photo's own markers."""
        width = image.shape[1]
        tolerance = marker_fit.set_tolerance(width)
        if self._set_geometry is None:
            order = [name] + [n for n in self.image_names() if n != name]
            found = marker_fit.collect_set_detections(
                order, lambda other: self._detect(other, image if other == name else None))
            self._set_geometry = marker_fit.fit_set(found, K, width, str(self.folder))
        own = self._detect(name, image)
        if own:
            error = marker_deviation(own, self._set_geometry)
            if error > tolerance:
                raise PhotoSetError(
                    f"{self.folder / name}: its markers lie {error:.1f} px from the board fitted "
                    f"to the set's photos (more than {tolerance:.1f} px): the camera or the board "
                    "moved; read the folder with markers='image'")
        return self._set_geometry

    # -- crops -------------------------------------------------------------------------------
    @staticmethod
    def _check_task(task: str) -> None:
        if task not in TASKS:
            raise PhotoSetError(f"task must be 'occupancy' or 'piece', got {task!r}")

    def crops(self, subimages: Sequence[SubImage], task: str) -> np.ndarray:
        """Cut the sub-images' crops with :mod:`twin.perception.crops`, each shifted by its
        ``shift``; every photo is loaded and warped once per call.

        Returns:
            ``"occupancy"``: (N, 100, 100, 3); ``"piece"``: (N, 200, 100, 3); uint8 RGB, in the
            order of ``subimages``.

        Raises:
            PhotoSetError: Unknown task, or a missing photo (see :meth:`available`); and see
                :meth:`geometry`.
        """
        self._check_task(task)
        subimages = list(subimages)
        out = np.zeros((len(subimages),) + TASKS[task], np.uint8)
        by_image: dict[str, list[int]] = {}
        for i, sub in enumerate(subimages):
            by_image.setdefault(sub.image_name, []).append(i)
        for name, indices in by_image.items():
            image = self.image(name)
            geometry = self.geometry(name, image)
            if task == "occupancy":
                top = _crops.occupancy_top_view(image, geometry)
                for i in indices:
                    out[i] = _crops.occupancy_crop(top, subimages[i].square, subimages[i].shift)
            else:
                top = _crops.piece_top_view(image, geometry)
                for i in indices:
                    out[i] = _crops.piece_crop(top, subimages[i].square, subimages[i].shift)
        return out


def _symbol(piece: chess.Piece | None) -> str:
    return "empty" if piece is None else piece.symbol()


def _png_size(path: Path) -> tuple[int, int] | None:
    """Return (height, width) from a PNG header, or None for another format."""
    try:
        with open(path, "rb") as f:
            head = f.read(24)
    except OSError:
        return None
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        return None
    return int.from_bytes(head[20:24], "big"), int.from_bytes(head[16:20], "big")
