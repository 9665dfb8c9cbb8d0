"""Recognition: an image and its board geometry -> the position, per-square probabilities, and
the two-step legality check.

The squares are cut with :mod:`twin.perception.crops`, the functions the training data was cut
with; the occupancy classifier sees all 64 squares in one batch, the piece classifier the
occupied ones in another (chesscog's two stages). :func:`twin.perception.fen.assemble_placement`
turns the probabilities into a placement square by square (``decode="argmax"``, chesscog's way),
or :func:`twin.perception.decode.decode_valid_placement` into the most probable placement with
one king a side and reachable material (``decode="valid"``; the piece classifier then sees the
squares whose occupancy reaches :data:`~twin.perception.decode.PIECE_SCREEN`, and the others
only when :func:`~twin.perception.decode.unclassified_squares_matter` says they could change the
placement, so that it is the one all 64 squares would give); :mod:`twin.perception.legality`
checks it (step 1: a
valid position, else :class:`~twin.perception.legality.Retry`; step 2, given the previous
position: the legal move that explains the change, else :class:`~twin.perception.legality.Halt`).

A models folder holds one checkpoint per task, ``DIR/occupancy`` and ``DIR/piece`` (each a
:mod:`twin.perception.classifier` folder, or a training run's output whose ``best`` is used).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import chess
import numpy as np

from twin.errors import RecognitionInputError
from twin.perception import board_side, crops, legality
from twin.perception.decode import (
    DECODERS,
    PIECE_SCREEN,
    decode_valid_placement,
    unclassified_squares_matter,
)
from twin.perception.fen import DEFAULT_THRESHOLD, Recognition, assemble_placement
from twin.perception.projection import BoardImageGeometry

__all__ = ["find_checkpoint", "BoardReading", "Recognizer"]


def find_checkpoint(models_dir: str | os.PathLike, task: str) -> Path:
    """Return the checkpoint folder of a task in a models folder.

    Looks for ``DIR/TASK/model.json``, then ``DIR/TASK/best/model.json``.

    Raises:
        twin.perception.errors.CheckpointError: Neither exists.
    """
    from twin.perception.errors import CheckpointError

    base = Path(models_dir) / task
    for folder in (base, base / "best"):
        if (folder / "model.json").is_file():
            return folder
    raise CheckpointError(f"no {task} checkpoint in {models_dir}: expected {base}/model.json "
                          f"or {base}/best/model.json")


@dataclass
class BoardReading:
    """What recognition read from one image.

    Attributes:
        recognition: The placement and per-square certainty (:class:`~twin.perception.fen.Recognition`).
        occupancy: (64,) probability that each square is occupied.
        pieces: (64, 12) piece class probabilities (zero rows on the squares the piece
            classifier did not see).
        classes: The piece classes of ``pieces``' columns.
        position: Step 1's outcome (:class:`~twin.perception.legality.Valid` or ``Retry``).
        move: Step 2's outcome when a previous position was given (``MoveFound``, ``NoChange``
            or ``Halt``), else None.
        seconds: Time per stage (crop, occupancy, piece, total).
        classified: (64,) bool, the squares the piece classifier saw.
    """

    recognition: Recognition
    occupancy: np.ndarray
    pieces: np.ndarray
    classes: tuple[str, ...]
    position: legality.PositionCheck
    move: legality.MoveOutcome | None = None
    seconds: dict[str, float] = field(default_factory=dict)
    classified: np.ndarray | None = None

    @property
    def outcome(self) -> str:
        """``"ok"`` (a valid position, and a legal move or no change), ``"retry"`` or ``"halt"``."""
        if isinstance(self.position, legality.Retry):
            return "retry"
        if isinstance(self.move, legality.Halt):
            return "halt"
        return "ok"

    def to_dict(self) -> dict:
        """A JSON-serialisable summary."""
        rec = self.recognition
        squares = {}
        for sq in chess.SQUARES:
            entry = {"occupied": round(float(self.occupancy[sq]), 5)}
            if rec.occupied[sq]:
                entry["pieces"] = {c: round(float(p), 5) for c, p in zip(self.classes, self.pieces[sq])}
            squares[chess.square_name(sq)] = entry
        out = {"outcome": self.outcome, "placement": rec.placement_fen,
               "fen": self.position.board.fen() if isinstance(self.position, legality.Valid) else None,
               "least_certain": [chess.square_name(s) for s in rec.least_certain(3)],
               "squares": squares, "seconds": {k: round(v, 4) for k, v in self.seconds.items()}}
        if isinstance(self.position, legality.Retry):
            out["retry_reasons"] = list(self.position.reasons)
        if isinstance(self.move, legality.MoveFound):
            out["move"] = {"uci": self.move.move.uci(), "san": self.move.san,
                           "fen_after": self.move.board_after.fen()}
            out["fen"] = self.move.board_after.fen()
        elif isinstance(self.move, legality.NoChange):
            out["move"] = None
        elif isinstance(self.move, legality.Halt):
            out["halt"] = {"reason": self.move.reason,
                           "differing_squares": [chess.square_name(s)
                                                 for s in self.move.differing_squares],
                           "candidates": [m.uci() for m in self.move.candidates]}
        return out


class Recognizer:
    """The two classifiers, ready to read boards.

    Args:
        models_dir: Folder with ``occupancy`` and ``piece`` checkpoints (see the module doc).
        occupancy, piece: Checkpoint folders given one by one (override ``models_dir``).
        device: ``"auto"``, ``"cpu"`` or ``"cuda"``.
        threshold: Occupancy probability above which a square is occupied (``"argmax"``).
        decode: ``"argmax"``, each square on its own (chesscog), or ``"valid"``, the most
            probable placement a game can reach (:mod:`twin.perception.decode`).
        any_side: Cut the crops as seen from the side the camera stands on, the placement
            turned back (:mod:`twin.perception.board_side`); False: always from White's side,
            as chesscog does.

    Raises:
        twin.perception.errors.CheckpointError: A checkpoint is missing or corrupt, or of the wrong task.
        RecognitionInputError: An unknown decoder.
    """

    def __init__(self, models_dir: str | os.PathLike | None = None, *,
                 occupancy: str | os.PathLike | None = None,
                 piece: str | os.PathLike | None = None,
                 device: str = "auto", threshold: float = DEFAULT_THRESHOLD,
                 decode: str = "argmax", any_side: bool = True):
        from twin.perception.classifier import Classifier
        from twin.perception.errors import CheckpointError

        if decode not in DECODERS:
            raise RecognitionInputError(f"unknown decoder {decode!r}: use one of {DECODERS}")

        if models_dir is None and (occupancy is None or piece is None):
            raise CheckpointError("give a models folder, or both an occupancy and a piece checkpoint")
        occupancy = occupancy or find_checkpoint(models_dir, "occupancy")
        piece = piece or find_checkpoint(models_dir, "piece")
        self.occupancy = Classifier(occupancy, device)
        self.piece = Classifier(piece, device)
        for clf, task in ((self.occupancy, "occupancy"), (self.piece, "piece")):
            if clf.task != task:
                raise CheckpointError(f"{clf.folder} is a {clf.task} checkpoint, not {task}")
        self.threshold = threshold
        self.decode = decode
        self.any_side = any_side

    def classify(self, image: np.ndarray, geometry: BoardImageGeometry
                 ) -> tuple[np.ndarray, np.ndarray, dict[str, float]]:
        """Run both classifiers on one image.

        Args:
            image: (H, W, 3) uint8 RGB.
            geometry: The board in this image.

        Returns:
            (64,) occupancy probabilities, (64, 12) piece probabilities (zero rows on the
            squares the piece classifier did not see: those the occupancy classifier calls
            empty, with ``decode="argmax"``; with ``"valid"``, those below
            :data:`~twin.perception.decode.PIECE_SCREEN`, unless their probabilities could
            change the decoded placement), and the seconds per stage.
        """
        p_occ, p_piece, _, seconds = self._classify(image, geometry)
        return p_occ, p_piece, seconds

    def _classify(self, image: np.ndarray, geometry: BoardImageGeometry
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, float]]:
        """:meth:`classify`, and the (64,) mask of the squares the piece classifier saw."""
        image = np.asarray(image)
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8:
            raise RecognitionInputError(f"the image must be (H, W, 3) uint8 RGB, got "
                                        f"{image.shape} {image.dtype}")
        t0 = time.perf_counter()
        # Crops are cut from the board turned so that the edge nearest the camera is rank 1's
        # (twin.perception.board_side); ``at[sq]`` is the turned board's square over ``sq``.
        view, at = board_side.as_seen(geometry, self.any_side)
        occ_crops = crops.occupancy_crops(image, view)
        t1 = time.perf_counter()
        p_occ = self.occupancy.predict_proba(occ_crops)[:, self.occupancy.classes.index("occupied")]
        p_occ = p_occ.astype(np.float64)[at]
        t2 = time.perf_counter()
        valid = self.decode == "valid"
        classified = p_occ >= PIECE_SCREEN if valid else p_occ > self.threshold
        p_piece = np.zeros((64, len(self.piece.classes)), np.float64)
        top_view = None
        if classified.any():
            top_view = crops.piece_top_view(image, view)
            squares = np.flatnonzero(classified)
            p_piece[squares] = self.piece.predict_proba(crops.cut_piece_crops(top_view, at[squares]))
        if valid and unclassified_squares_matter(p_occ, np.clip(p_piece, 0.0, 1.0), classified,
                                                 classes=self.piece.classes):
            if top_view is None:
                top_view = crops.piece_top_view(image, view)
            squares = np.flatnonzero(~classified)
            p_piece[squares] = self.piece.predict_proba(crops.cut_piece_crops(top_view, at[squares]))
            classified[:] = True
        t3 = time.perf_counter()
        return p_occ, p_piece, classified, {"crop_occupancy": t1 - t0, "occupancy": t2 - t1,
                                            "piece": t3 - t2}

    def read(self, image: np.ndarray, geometry: BoardImageGeometry,
             previous: chess.Board | None = None, turn: chess.Color | None = None) -> BoardReading:
        """Recognize the position in an image and check it.

        Args:
            image: (H, W, 3) uint8 RGB.
            geometry: The board in this image (projected from a localized pose, or from
                labelled corners: :func:`twin.perception.projection.geometry_from_corners`).
            previous: The last known position: step 2 looks for the move that explains the change.
            turn: Side to move when there is no previous position (default White).

        Returns:
            The :class:`BoardReading`.
        """
        t0 = time.perf_counter()
        p_occ, p_piece, classified, seconds = self._classify(image, geometry)
        p_piece = np.clip(p_piece, 0.0, 1.0)
        if self.decode == "valid":
            recognition = decode_valid_placement(p_occ, p_piece, classes=self.piece.classes)
        else:
            recognition = assemble_placement(p_occ, p_piece, threshold=self.threshold,
                                             classes=self.piece.classes)
        if previous is None:
            board = legality.placement_to_board(recognition.placement_fen,
                                                turn=chess.WHITE if turn is None else turn)
        else:
            board = legality.placement_to_board(recognition.placement_fen, previous=previous,
                                                turn=turn)
        position = legality.check_position(board)
        move = None
        if previous is not None and isinstance(position, legality.Valid):
            move = legality.explain_change(previous, recognition.placement_fen)
        elif previous is not None and recognition.placement_fen == previous.board_fen():
            move = legality.NoChange()
        seconds["total"] = time.perf_counter() - t0
        return BoardReading(recognition, p_occ, p_piece, self.piece.classes, position, move, seconds,
                            classified)
