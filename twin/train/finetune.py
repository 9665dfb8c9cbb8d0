"""Fine-tuning on a piece-square set with the protocol of the paper's supplement (Part B).

The sub-images of the chosen training set (``d``, ``d+r`` or ``d+rr``) on the key squares
(``3x3`` or ``4x4``) train; the other squares' sub-images are cut 20:80 into validation and test
(:func:`twin.core.piece_square_protocol.finetune_split`). The base checkpoint's head trains
first (lr 1e-3), then all of it (lr 1e-4), with Adam, through :class:`twin.train.trainer.Trainer`.
The best checkpoint (on validation) is then evaluated on the split's test set, on subset S
(every D sub-image with its crop window shifted a quarter square) and, when a game set G is
given, on G's unique piece-square pairs.

The folder of photos is read by :class:`twin.perception.photo_set.PhotoSet`: the twin's simulated
set (``twin datagen piece-square``) or a user's own photos in the same layout.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from twin.core import piece_square_protocol as protocol
from twin.files import write_json_atomic
from twin.perception.classifier import load_checkpoint
from twin.perception.errors import TrainingDataError
from twin.perception.network_input import prepare_crops
from twin.perception.tasks import get_task
from twin.train.data import ArrayChunks, CropArrays
from twin.train.evaluate import evaluate
from twin.train.plots import draw_confusion
from twin.train.options import check_output_folder
from twin.train.trainer import TrainConfig, Trainer

__all__ = ["for_task", "photo_arrays", "finetune"]


def for_task(subimages: Sequence[protocol.SubImage], task: str) -> list[protocol.SubImage]:
    """Keep the sub-images a task is trained or tested on (the piece task: occupied squares)."""
    return [s for s in subimages if task == "occupancy" or s.piece is not None]


def photo_arrays(photos, subimages: Sequence[protocol.SubImage], task: str,
                 input_hw: tuple[int, int]) -> CropArrays:
    """Crops and labels of sub-images from a photo set, prepared at the input size.

    Args:
        photos: A :class:`twin.perception.photo_set.PhotoSet`.
        subimages: The sub-images (those whose photo is missing are left out).
        task: ``"occupancy"`` or ``"piece"``.
        input_hw: Network input size.
    """
    t = get_task(task)
    subs = photos.available(for_task(subimages, task))
    if not subs:
        return CropArrays.concat([], input_hw)
    raw = photos.crops(subs, task)
    labels = photos.labels(subs, task)
    y = np.array([int(v) if task == "occupancy" else t.classes.index(v) for v in labels], np.int64)
    squares = np.array([s.square for s in subs], np.int64)
    return CropArrays(prepare_crops(raw, input_hw), y, np.full(len(subs), -1, np.int64), squares)


def _score(model, arrays: CropArrays, classes, device, name: str, out: Path) -> dict | None:
    if len(arrays) == 0:
        return None
    ev = evaluate(model, arrays, classes, device)
    draw_confusion(np.array(ev["confusion"]), classes, out / f"confusion_{name}.png", name)
    return {k: v for k, v in ev.items() if k != "pred"}


def finetune(data: str | os.PathLike, base: str | os.PathLike, out: str | os.PathLike, *,
             key_squares: str = "4x4", train_set: str = "d", epochs: tuple[int, int] = (500, 500),
             game: str | os.PathLike | None = None, seed: int = 0, batch_size: int = 32,
             lr_head: float = 1e-3, lr_all: float = 1e-4, amp: bool = False, cosine: bool = False,
             device: str = "auto",
             resume: bool = False, progress: bool = True) -> dict:
    """Fine-tune a checkpoint on a piece-square set and evaluate it.

    Args:
        data: The piece-square photo folder.
        base: The checkpoint to start from (its task, architecture and input size are kept).
        out: Output folder (a :class:`~twin.train.trainer.Trainer` run plus ``results.json``).
        key_squares: ``"3x3"`` or ``"4x4"``.
        train_set: ``"d"``, ``"d+r"`` or ``"d+rr"``.
        epochs: (head, all) epochs.
        game: A game-set folder (``twin datagen game``) to test on as well.
        seed: Seed of the split and of training.
        batch_size, lr_head, lr_all, amp, cosine, device, resume, progress: As for training.

    Returns:
        The results (also written to ``out/results.json``): sizes, test / S / G accuracies and
        confusion matrices, training history.

    Raises:
        twin.errors.OutputError: ``out`` cannot be written (checked before anything is read).
        TrainingDataError: No training sub-image found in the folder.
        twin.perception.errors.CheckpointError: An unusable base checkpoint.
    """
    from twin.perception.photo_set import PhotoSet

    check_output_folder(out)
    model, meta = load_checkpoint(base)
    task = meta["task"]
    classes = tuple(meta["classes"])
    input_hw = tuple(meta["input_hw"])
    photos = PhotoSet(data)
    split = protocol.finetune_split(key_squares, train_set, seed)
    train_arrays = photo_arrays(photos, split.train, task, input_hw)
    if len(train_arrays) == 0:
        raise TrainingDataError(f"{data}: none of the {key_squares} key squares' photos of the "
                                f"{train_set} set is there")
    val_arrays = photo_arrays(photos, split.val, task, input_hw)
    cfg = TrainConfig(task=task, arch=meta["arch"], epochs_head=epochs[0], epochs_all=epochs[1],
                      lr_head=lr_head, lr_all=lr_all, batch_size=batch_size, seed=seed, amp=amp,
                      cosine=cosine,
                      device=device, base=str(base), input_hw_fixed=list(input_hw),
                      notes={"data": str(data), "key_squares": key_squares, "train_set": train_set})
    test_arrays = photo_arrays(photos, split.test, task, input_hw)
    # The base model as it is, before training changes it in place.
    before = evaluate(model, test_arrays, classes) if len(test_arrays) else None
    out = Path(out)
    trainer = Trainer(cfg, out, ArrayChunks(train_arrays), val_arrays, base_model=model,
                      resume=resume, progress=progress)
    summary = trainer.run()
    best = trainer.best_model
    results = {
        "base": str(base), "data": str(data), "task": task, "arch": meta["arch"],
        "key_squares": key_squares, "train_set": train_set, "epochs": list(epochs),
        "sizes": {"train": len(train_arrays), "val": len(val_arrays), "test": len(test_arrays)},
        "best_epoch": summary["best"]["epoch"] if summary["best"] else None,
        "seconds_training": summary["seconds_training"],
        "test_before": None if before is None else {k: v for k, v in before.items()
                                                    if k not in ("pred", "confusion")},
    }
    results["test"] = _score(best, test_arrays, classes, summary["device"], "test", out)
    s_arrays = photo_arrays(photos, protocol.subset_s(), task, input_hw)
    results["sizes"]["S"] = len(s_arrays)
    results["S"] = _score(best, s_arrays, classes, summary["device"], "S", out)
    if game is not None:
        games = PhotoSet(game)
        g_arrays = photo_arrays(games, games.game_subimages(), task, input_hw)
        results["sizes"]["G"] = len(g_arrays)
        results["G"] = _score(best, g_arrays, classes, summary["device"], "G", out)
    results["history"] = summary["history"]
    write_json_atomic(out / "results.json", results, sort_keys=True)
    return results
