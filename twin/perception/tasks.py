"""The two classification tasks over square crops and their fixed facts.

A task names its classes (in the order of the model's outputs), the crop it reads (cut by
:mod:`twin.perception.crops`, the functions recognition uses at run time) and the crop's size.
Nothing here imports torch or MuJoCo. Training (:mod:`twin.train`) and loading a checkpoint
(:mod:`twin.perception.classifier`) both read them here.
"""

from __future__ import annotations

from dataclasses import dataclass

from twin.core.piece_classes import PIECE_CLASSES
from twin.perception import crops
from twin.perception.errors import TrainingDataError

__all__ = ["Task", "TASKS", "OCCUPANCY", "PIECE", "ARCHITECTURE_NAMES", "get_task",
           "crop_geometry"]

#: The architectures :mod:`twin.perception.networks` builds (named here so that the command line
#: can list them without importing torch).
ARCHITECTURE_NAMES = ("resnet34", "inception_v3", "resnet18", "mobilenet_v3_small", "small_cnn")


@dataclass(frozen=True)
class Task:
    """One classifier's task.

    Attributes:
        name: ``"occupancy"`` or ``"piece"``.
        classes: Output classes in order: ``("empty", "occupied")``, or the 12 FEN symbols of
            :data:`twin.core.piece_classes.PIECE_CLASSES`.
        crop_hw: (height, width) of the crop in pixels, as cut.
    """

    name: str
    classes: tuple[str, ...]
    crop_hw: tuple[int, int]


OCCUPANCY = Task("occupancy", ("empty", "occupied"),
                 (crops.OCCUPANCY_CROP_PX, crops.OCCUPANCY_CROP_PX))
PIECE = Task("piece", PIECE_CLASSES, (crops.PIECE_CROP_SIZE[1], crops.PIECE_CROP_SIZE[0]))
TASKS = {t.name: t for t in (OCCUPANCY, PIECE)}


def get_task(name: str) -> Task:
    """Return a task by name.

    Raises:
        TrainingDataError: Not ``occupancy`` or ``piece``.
    """
    try:
        return TASKS[name]
    except KeyError:
        raise TrainingDataError(f"unknown task {name!r}: choose occupancy or piece") from None


def crop_geometry() -> dict:
    """Return the crop geometry that a checkpoint records (chesscog's, see twin.perception.crops)."""
    return {
        "square_px": crops.SQUARE_PX,
        "occupancy_margin_px": crops.OCCUPANCY_MARGIN_PX,
        "piece_margin_px": crops.PIECE_MARGIN_PX,
        "occupancy_crop_px": crops.OCCUPANCY_CROP_PX,
        "piece_crop_wh": list(crops.PIECE_CROP_SIZE),
        "piece_height_increase": list(crops.PIECE_HEIGHT_INCREASE),
        "piece_width_increase": list(crops.PIECE_WIDTH_INCREASE),
        "files_a_to_d_mirrored": True,
    }
