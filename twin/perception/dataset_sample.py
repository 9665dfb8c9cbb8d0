"""One sample of a data set, read back for recognition: its image, camera and board.

``twin recognize --dataset DIR --index I`` reads the data sets this project writes, by their
documented file formats (perception does not import the data generator, which stands beside it
on the same floor; see ``docs/architecture.md``):

* a ``twin datagen`` folder (``docs/datagen.md``, "Storage"): ``manifest.json`` lists the shards
  (``file``, ``start``, ``stop``, and when recorded the shard's ``bytes`` and ``sha256``); the
  sample is row ``I - start`` of the group ``data`` of its HDF5 shard, fields ``image`` (encoded
  JPEG or PNG), ``K``, ``T_world_cam``, ``board_pose`` and ``fen``. A shard whose size or
  SHA-256 differs from its record is refused, as the data generator's own reader refuses it.
* a chesscog export (``twin datagen export --format chesscog``): ``<split>/<index>.png`` with
  ``<index>.json`` beside it, the camera record under the JSON's ``twin`` key.

``tests/perception/test_dataset_sample.py`` reads a data set made by ``twin.datagen`` with both
this module and ``twin.datagen.reader`` and checks that they agree.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from twin.perception.camera_record import record_of
from twin.perception.errors import SampleError

__all__ = ["DATASET_FORMAT", "DatasetSample", "read_dataset_sample"]

#: ``format`` of a data set's manifest and shards (``twin.datagen.settings.FORMAT``).
DATASET_FORMAT = "chess-twin-datagen"
#: The group of a shard that holds one dataset per field.
SHARD_GROUP = "data"


@dataclass
class DatasetSample:
    """What recognition needs of one stored sample.

    Attributes:
        image: (H, W, 3) uint8 RGB.
        camera: The camera record: ``K``, ``T_world_cam`` and ``board_pose``
            (:mod:`twin.perception.camera_record`).
        fen: The true position (a full FEN, or the placement alone).
        where: The sample, for messages: ``DIR[I] (shard_00000.h5)`` or the label file.
    """

    image: np.ndarray
    camera: dict
    fen: str
    where: str


def read_dataset_sample(folder: str | os.PathLike, index: int) -> DatasetSample:
    """Read sample ``index`` of a ``twin datagen`` folder or of a chesscog export.

    Raises:
        SampleError: No such folder, neither kind of data set in it, an index out of range, a
            missing, damaged or unreadable shard or image, a label file without its camera.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise SampleError(f"data set folder not found: {folder}")
    if index < 0:
        raise SampleError(f"--index must be >= 0, got {index}")
    if (folder / "manifest.json").is_file():
        return _read_shard_sample(folder, index)
    labels = _export_labels(folder)
    if labels:
        return _read_export_sample(folder, labels, index)
    raise SampleError(f"{folder} is neither a twin datagen data set (no manifest.json) nor a "
                      f"chesscog export (no <index>.json label files)")


def _decode_rgb(data: bytes | np.ndarray, where: str) -> np.ndarray:
    import cv2

    blob = np.frombuffer(bytes(data), np.uint8)
    image = cv2.imdecode(blob, cv2.IMREAD_COLOR) if blob.size else None  # OpenCV raises on b""
    if image is None:
        raise SampleError(f"{where}: the image cannot be decoded")
    return image[..., ::-1].copy()


def _read_shard_sample(folder: Path, index: int) -> DatasetSample:
    from twin.files import sha256_file

    path = folder / "manifest.json"
    try:
        manifest = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise SampleError(f"cannot read {path}: {exc}") from None
    if not isinstance(manifest, dict) or manifest.get("format") != DATASET_FORMAT:
        raise SampleError(f"{path} is not a {DATASET_FORMAT} manifest")
    try:
        count = len(manifest["positions"])
        entry = next((e for e in manifest["shards"] if int(e["start"]) <= index < int(e["stop"])),
                     None)
        shard = None if entry is None else folder / str(entry["file"])
    except (KeyError, TypeError, ValueError) as exc:
        raise SampleError(f"{path} is damaged: {exc}") from None
    if index >= count or entry is None:
        raise SampleError(f"--index {index} is out of range: {folder} holds {count} samples "
                          f"(0..{count - 1})")
    where = f"{folder}[{index}] ({shard.name})"
    resume = f"run twin datagen --resume --out {folder} to make it"
    if not shard.is_file():
        raise SampleError(f"{where}: the shard is missing (the data set is incomplete); {resume}")
    if "bytes" in entry and shard.stat().st_size != entry["bytes"]:
        raise SampleError(f"damaged shard {shard}: it is {shard.stat().st_size} bytes, the "
                          f"manifest says {entry['bytes']}; {resume} again")
    if "sha256" in entry and sha256_file(shard) != entry["sha256"]:
        raise SampleError(f"damaged shard {shard}: its SHA-256 differs from the manifest's; "
                          f"{resume} again")
    import h5py

    row = index - int(entry["start"])
    try:
        with h5py.File(shard, "r") as f:
            if f.attrs.get("format") != DATASET_FORMAT:
                raise SampleError(f"{shard} is not a {DATASET_FORMAT} shard")
            data = f[SHARD_GROUP]
            blob = data["image"][row]
            camera = {"K": np.asarray(data["K"][row]).tolist(),
                      "T_world_cam": np.asarray(data["T_world_cam"][row]).tolist(),
                      "board_pose": np.asarray(data["board_pose"][row]).tolist()}
            fen = data["fen"][row]
    except SampleError:
        raise
    except Exception as exc:  # h5py raises OSError, KeyError, ValueError, RuntimeError...
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SampleError(f"{where}: the shard cannot be read ({first}); {resume} again") from None
    fen = fen.decode("utf-8") if isinstance(fen, bytes) else str(fen)
    return DatasetSample(_decode_rgb(blob, where), camera, fen, where)


def _export_labels(folder: Path) -> dict[int, Path]:
    """Return sample index -> label JSON of a chesscog export (its split folders or one)."""
    found = {}
    for path in sorted(folder.glob("*.json")) + sorted(folder.glob("*/*.json")):
        if path.stem.isdigit() and path.with_suffix(".png").is_file():
            found.setdefault(int(path.stem), path)
    return found


def _read_export_sample(folder: Path, labels: dict[int, Path], index: int) -> DatasetSample:
    if index not in labels:
        raise SampleError(f"--index {index} is not in the export {folder}: it holds samples "
                          f"{min(labels)}..{max(labels)} ({len(labels)} label files)")
    path = labels[index]
    try:
        label = json.loads(path.read_text())
        data = path.with_suffix(".png").read_bytes()
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise SampleError(f"cannot read {path}: {exc}") from None
    from twin.errors import CameraRecordError

    try:
        camera = record_of(label, str(path))
    except CameraRecordError:
        raise SampleError(f"{path} holds no camera (a chesscog label without the twin key: "
                          f"give the image with --image and its --corners)") from None
    if "board_pose" not in camera:
        raise SampleError(f"{path}: its camera has no board_pose")
    twin = label.get("twin", {}) if isinstance(label, dict) else {}
    fen = twin.get("full_fen") or label.get("fen", "")
    if not fen:
        raise SampleError(f"{path} holds no position (no 'fen' in the label)")
    return DatasetSample(_decode_rgb(data, str(path)), camera, str(fen), str(path))
