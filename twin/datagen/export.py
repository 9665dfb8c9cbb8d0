"""Export a data set to chesscog's layout: one image and one JSON label file per sample.

chesscog's renders are ``<split>/<name>.png`` with ``<split>/<name>.json`` beside them, the JSON
holding ``fen`` (the board part of the FEN), ``white_turn``, ``corners`` (the four playing-area
corners in pixels) and ``pieces`` (``piece``, ``square``, ``box`` = x, y, w, h in pixels); tools
that read chesscog's data (its ``create_dataset`` scripts sort the corners themselves) read
these. Here the corners are in the order a1, h1, h8, a8, and a ``twin`` key adds the other
labels (camera, grid, visibility, randomization).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import chess
import cv2
import numpy as np

from twin.datagen.errors import DatasetDirError
from twin.datagen.reader import StoredSample, SyntheticDataset
from twin.datagen.stats import check_dataset

#: Export formats.
EXPORT_FORMATS = ("chesscog",)


def chesscog_label(sample: StoredSample) -> dict:
    """Return a sample's labels as chesscog's JSON record (plus a ``twin`` key)."""
    bbox = np.asarray(sample.bbox)
    pieces = [{"piece": symbol, "square": chess.square_name(sq),
               "box": [int(v) for v in bbox[sq]]}
              for sq, symbol in sorted(sample.piece_symbols().items())]
    visibility = np.asarray(sample.visibility)
    return {
        "fen": sample.board.board_fen(),
        "white_turn": sample.white_to_move,
        "corners": np.asarray(sample.corners_px, dtype=float).round(3).tolist(),
        "pieces": pieces,
        "twin": {
            "index": int(sample.index), "seed": int(sample.seed), "split": sample.split,
            "full_fen": sample.fen, "corner_order": ["a1", "h1", "h8", "a8"],
            "grid_px": np.asarray(sample.grid_px, dtype=float).round(3).tolist(),
            "K": np.asarray(sample.K).tolist(), "T_world_cam": np.asarray(sample.T_world_cam).tolist(),
            "board_pose": np.asarray(sample.board_pose).tolist(),
            "joint_qpos": np.asarray(sample.joint_qpos).tolist(), "view": sample.view,
            "visibility": {chess.square_name(sq): round(float(visibility[sq]), 4)
                           for sq in sample.piece_symbols()},
            "params": sample.params(),
        },
    }


def export_chesscog(folder: str | os.PathLike, out: str | os.PathLike) -> int:
    """Write every stored sample as ``out/<split>/<index>.png`` and ``.json``; return the count.

    Raises:
        DatasetDirError: If ``out`` exists and is not an empty folder.
        twin.datagen.errors.DatasetError: If ``folder`` is not a readable data set.
    """
    out = Path(out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise DatasetDirError(f"{out} exists and is not an empty folder")
    count = 0
    with SyntheticDataset(folder) as ds:
        check_dataset(ds, verify=True)  # a damaged shard stops the export before any file
        width = len(str(len(ds.manifest.positions) - 1))
        try:
            for shard in ds.available():
                start, stop = ds.manifest.config.shard_ranges()[shard]
                for index in range(start, stop):
                    sample = ds.sample(index)
                    split_dir = out / sample.split
                    split_dir.mkdir(parents=True, exist_ok=True)
                    stem = f"{index:0{width}d}"
                    if not cv2.imwrite(str(split_dir / f"{stem}.png"), sample.image(bgr=True)):
                        raise OSError(f"cannot write {split_dir / stem}.png")
                    (split_dir / f"{stem}.json").write_text(json.dumps(chesscog_label(sample)))
                    count += 1
        except OSError as exc:
            raise DatasetDirError(f"cannot export to {out}: {exc.strerror or exc}") from None
    return count
