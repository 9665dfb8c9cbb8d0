"""Few-shot adaptation to real photos, as chesscog does it: ``twin finetune --photos DIR``.

The folder holds labelled photos in chesscog's layout: each image (``NAME.png``, ``.jpg`` or
``.jpeg``) with ``NAME.json`` beside it::

    {"fen": "rnbqkbnr/pppppppp/8/8/4P3/8/PPPP1PPP/RNBQKBNR b KQkq - 0 1",
     "corners": [[412, 220], [1490, 231], [1702, 1003], [197, 990]],
     "white_turn": true}

``fen``: the position (its first field, the placement, is what is read). ``corners``: the four
outer corners of the playing area in pixels, in any order. As chesscog does, they are sorted
into the image's top-left, top-right, bottom-right and bottom-left, which are a8, h8, h1 and a1
for a photo taken from White's side; ``"white_turn": false`` (chesscog's key) says the photo was
taken from Black's, and the corners are turned. A ``"corners_order": "a1,h1,h8,a8"`` entry
gives them in that order instead, from any side.

The photos are split, by the seed, into those that train (``train``) and those held out
(``held_out``: ``--holdout N``, by default a third of them, at least one), which are never
trained on. Both classifiers (``--models DIR``, default the shipped ones) are fine-tuned on the
training photos' crops, cut with the recognizer's own functions (:mod:`twin.perception.crops`,
as seen from the camera's side: :func:`twin.perception.board_side.as_seen`), head first, then
all weights (:class:`twin.train.trainer.Trainer`, the last epoch kept: there is no validation
set to choose by when there are a handful of photos). Before and after, the held-out photos are
read whole (:class:`twin.perception.recognize.Recognizer`, both decoders) and each classifier is
scored on their crops.

``OUT`` is then a models folder (``OUT/occupancy/best``, ``OUT/piece/best``: ``--models OUT``
for ``twin recognize`` and ``twin play``), with ``OUT/results.json``.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import chess
import numpy as np

from twin.files import write_json_atomic
from twin.perception import board_side, crops
from twin.perception.errors import PhotoSetError, TrainingDataError
from twin.perception.network_input import prepare_crops
from twin.perception.projection import BoardImageGeometry, geometry_from_corners
from twin.train.data import CropArrays

__all__ = ["LabelledPhoto", "read_labelled_photos", "sort_corners", "photo_crop_arrays",
           "split_photos", "finetune_photos"]

PHOTO_SUFFIXES = (".png", ".jpg", ".jpeg")
TASK_NAMES = ("occupancy", "piece")


@dataclass(frozen=True)
class LabelledPhoto:
    """One labelled photo: its file, its placement and its corners (a1, h1, h8, a8, px)."""

    name: str
    path: Path
    board: chess.BaseBoard
    corners: np.ndarray

    def image(self) -> np.ndarray:
        """The photo as (H, W, 3) uint8 RGB."""
        import cv2

        bgr = cv2.imread(str(self.path), cv2.IMREAD_COLOR)
        if bgr is None:
            raise PhotoSetError(f"{self.path}: not an image OpenCV can read")
        return np.ascontiguousarray(bgr[:, :, ::-1])

    def geometry(self) -> BoardImageGeometry:
        return geometry_from_corners(self.corners)


def sort_corners(points, white_side: bool = True) -> np.ndarray:
    """Return four unordered corner points as a1, h1, h8, a8 (see the module docstring)."""
    pts = np.asarray(points, dtype=float)
    by_y = pts[np.argsort(pts[:, 1], kind="stable")]
    top = by_y[:2][np.argsort(by_y[:2, 0], kind="stable")]
    bottom = by_y[2:][np.argsort(by_y[2:, 0], kind="stable")]
    top_left, top_right, bottom_left, bottom_right = top[0], top[1], bottom[0], bottom[1]
    if white_side:
        return np.stack([bottom_left, bottom_right, top_right, top_left])
    return np.stack([top_right, top_left, bottom_left, bottom_right])


def _label(path: Path) -> LabelledPhoto:
    label = path.with_suffix(".json")
    if not label.is_file():
        raise PhotoSetError(f"{path}: no label {label.name} beside it (fen and corners)")
    try:
        data = json.loads(label.read_text())
        board = chess.BaseBoard(str(data["fen"]).split()[0])
        points = np.asarray(data["corners"], dtype=float)
    except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
        raise PhotoSetError(f"{label}: not a photo label with a fen and four corners "
                            f"({type(exc).__name__}: {exc})") from None
    if points.shape != (4, 2) or not np.all(np.isfinite(points)):
        raise PhotoSetError(f"{label}: corners must be four [x, y] points, got shape "
                            f"{points.shape}")
    order = data.get("corners_order")
    if order is None:
        corners = sort_corners(points, white_side=bool(data.get("white_turn", True)))
    elif [s.strip() for s in str(order).split(",")] == ["a1", "h1", "h8", "a8"]:
        corners = points
    else:
        raise PhotoSetError(f"{label}: corners_order must be 'a1,h1,h8,a8', got {order!r}")
    return LabelledPhoto(path.stem, path, board, corners)


def read_labelled_photos(folder: str | os.PathLike) -> list[LabelledPhoto]:
    """Return the labelled photos of a folder, by name.

    Raises:
        PhotoSetError: No folder, no photo in it, or a photo without a usable label (named).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise PhotoSetError(f"--photos {folder}: no such folder")
    paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in PHOTO_SUFFIXES)
    if not paths:
        raise PhotoSetError(f"--photos {folder}: no photo ({', '.join(PHOTO_SUFFIXES)}) in it")
    return [_label(p) for p in paths]


def split_photos(photos: list[LabelledPhoto], holdout: int | None, seed: int
                 ) -> tuple[list[LabelledPhoto], list[LabelledPhoto]]:
    """Return (train, held out): ``holdout`` photos (default a third, at least one) drawn by
    the seed are held out.

    Raises:
        TrainingDataError: Fewer than two photos, or a hold-out that leaves none to train on.
    """
    n = len(photos)
    count = max(1, n // 3) if holdout is None else holdout
    if n < 2 or not 1 <= count < n:
        raise TrainingDataError(f"{n} photos cannot be split into training photos and "
                                f"{count} held out: give at least two photos and "
                                f"--holdout between 1 and {max(n - 1, 1)}")
    order = np.random.default_rng(seed).permutation(n)
    held = set(order[:count].tolist())
    return ([p for i, p in enumerate(photos) if i not in held],
            [p for i, p in enumerate(photos) if i in held])


def photo_crop_arrays(photos: list[LabelledPhoto], task: str, classes, input_hw
                      ) -> CropArrays:
    """The crops of every square (occupancy) or every occupied square (piece) of the photos,
    cut as the recognizer cuts them, labelled from the photos' placements."""
    parts = []
    for index, photo in enumerate(photos):
        image = photo.image()
        view, at = board_side.as_seen(photo.geometry())
        if task == "occupancy":
            squares = list(chess.SQUARES)
            raw = crops.occupancy_crops(image, view)[at]
            labels = ["occupied" if photo.board.piece_at(sq) else "empty" for sq in squares]
        else:
            squares = sorted(photo.board.piece_map())
            if not squares:
                continue
            raw = crops.cut_piece_crops(crops.piece_top_view(image, view), at[squares])
            labels = [photo.board.piece_at(sq).symbol() for sq in squares]
        y = np.array([list(classes).index(_class_name(task, v)) for v in labels], np.int64)
        parts.append(CropArrays(prepare_crops(raw, input_hw), y,
                                np.full(len(y), index, np.int64), np.array(squares, np.int64)))
    return CropArrays.concat(parts, tuple(input_hw))


def _class_name(task: str, label: str) -> str:
    if task == "occupancy":
        return label
    from twin.perception.fen import piece_to_class

    return piece_to_class(chess.Piece.from_symbol(label))


def _read_boards(models_dir, photos: list[LabelledPhoto]) -> dict:
    """Read the held-out photos whole with both decoders: squares and boards right."""
    import copy

    from twin.perception.recognize import Recognizer

    argmax = Recognizer(models_dir, device="cpu", decode="argmax", any_side=True)
    valid = copy.copy(argmax)  # the same classifiers, the other decoder
    valid.decode = "valid"
    readers = {"argmax": argmax, "valid": valid}
    tally = {decode: {"squares": 0, "boards": 0} for decode in readers}
    for photo in photos:
        image, geometry = photo.image(), photo.geometry()  # each photo decoded once
        for decode, recognizer in readers.items():
            got = chess.BaseBoard(recognizer.read(image, geometry).recognition.placement_fen)
            same = sum(got.piece_at(sq) == photo.board.piece_at(sq) for sq in chess.SQUARES)
            tally[decode]["squares"] += same
            tally[decode]["boards"] += same == 64
    return {decode: {"squares": t["squares"] / (64 * len(photos)),
                     "boards": t["boards"] / len(photos)} for decode, t in tally.items()}


def _scores(models_dir, photos, arrays_by_task, models: dict) -> dict:
    """The held-out figures of the classifiers in ``models_dir`` (``models``: task -> the
    loaded classifier and its metadata)."""
    from twin.train.evaluate import evaluate

    scores = {"read": _read_boards(models_dir, photos)}
    for task, arrays in arrays_by_task.items():
        model, meta = models[task]
        ev = evaluate(model, arrays, tuple(meta["classes"]))
        scores[task] = {"accuracy": ev["accuracy"], "n": ev["n"], "errors": ev["errors"]}
    return scores


def finetune_photos(folder: str | os.PathLike, out: str | os.PathLike, *,
                    models: str | os.PathLike | None = None, holdout: int | None = None,
                    epochs: tuple[int, int] = (3, 3), seed: int = 0, batch_size: int = 32,
                    lr_head: float = 1e-3, lr_all: float = 1e-4, device: str = "auto",
                    progress: bool = True) -> dict:
    """Fine-tune both classifiers on labelled photos (see the module docstring).

    Returns:
        The results (also in ``OUT/results.json``): the split, sizes, and ``before`` /
        ``after`` on the held-out photos (``read``: squares and boards right per decoder;
        ``occupancy`` and ``piece``: each classifier's crop accuracy).

    Raises:
        PhotoSetError: A folder or label that cannot be read (named).
        TrainingDataError: Too few photos to split.
        twin.perception.errors.CheckpointError: Unusable base models.
    """
    from twin.perception.classifier import load_checkpoint
    from twin.perception.recognize import find_checkpoint
    from twin.perception.shipped import resolve_models
    from twin.train.data import ArrayChunks
    from twin.train.options import check_output_folder
    from twin.train.trainer import TrainConfig, Trainer

    check_output_folder(out)
    out = Path(out)
    photos = read_labelled_photos(folder)
    train, held = split_photos(photos, holdout, seed)
    base_dir = resolve_models(models)
    bases = {task: find_checkpoint(base_dir, task) for task in TASK_NAMES}
    loaded = {task: load_checkpoint(bases[task]) for task in TASK_NAMES}
    held_arrays, train_arrays = {}, {}
    for task in TASK_NAMES:
        meta = loaded[task][1]
        hw = tuple(meta["input_hw"])
        train_arrays[task] = photo_crop_arrays(train, task, meta["classes"], hw)
        held_arrays[task] = photo_crop_arrays(held, task, meta["classes"], hw)
    results = {"photos": str(folder), "models": str(base_dir), "seed": seed,
               "epochs": list(epochs),
               "train": [p.name for p in train], "held_out": [p.name for p in held],
               "sizes": {t: {"train": len(train_arrays[t]), "held_out": len(held_arrays[t])}
                         for t in TASK_NAMES},
               "before": _scores(base_dir, held, held_arrays, loaded)}
    for task in TASK_NAMES:
        model, meta = loaded[task]  # trained in place from here on
        cfg = TrainConfig(task=task, arch=meta["arch"], epochs_head=epochs[0],
                          epochs_all=epochs[1], lr_head=lr_head, lr_all=lr_all,
                          batch_size=batch_size, seed=seed, device=device, base=str(bases[task]),
                          input_hw_fixed=list(meta["input_hw"]),
                          notes={"photos": str(folder), "train": results["train"]})
        Trainer(cfg, out / task, ArrayChunks(train_arrays[task]), None, base_model=model,
                progress=progress).run()
    adapted = {task: load_checkpoint(find_checkpoint(out, task)) for task in TASK_NAMES}
    results["after"] = _scores(out, held, held_arrays, adapted)
    write_json_atomic(out / "results.json", results, sort_keys=True)
    return results
