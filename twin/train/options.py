"""The options of ``twin train`` and ``twin finetune``, checked before torch is imported.

Nothing here imports torch, MuJoCo or OpenCV: a bad ``--epochs``, a ``--data`` folder that is not
there or an ``--out`` that cannot be written is reported in a fraction of a second, before the
heavy imports and long before any data is read or any weight trained.

Resume. A run's settings are saved in ``OUT/config.json`` (:class:`twin.train.trainer.TrainConfig`
as JSON). ``twin train --resume`` takes every option it is not given from there and compares every
option it is given with the saved value: a mismatch is refused with one line naming the option and
both values, since the saved state could only be continued with the saved settings.

Paths. A new run stores its data set folder (and a ``--pretrained`` weights file) as absolute
paths, so that it can be resumed from any working directory. Runs saved before that may hold a
relative path: it is read as before, relative to the current working directory.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from twin.arguments import can_create_in
from twin.errors import OutputError
from twin.perception.errors import TrainingDataError
from twin.train.errors import TrainOptionError

__all__ = ["CONFIG_FILE", "STATE_FILE", "TRAIN_OPTIONS", "parse_epochs", "absolute_path",
           "check_output_folder", "check_input_folder", "train_config_dict"]

#: The run's settings and its whole state, in the output folder (see :mod:`twin.train.trainer`).
CONFIG_FILE = "config.json"
STATE_FILE = "state.pt"

#: ``twin train``'s options that make up a run: (option, key of the saved config, default).
#: A key ``notes.NAME`` is an entry of the config's ``notes``; ``--epochs`` covers two keys.
TRAIN_OPTIONS = (
    ("--data", "notes.data", None),
    ("--task", "task", None),
    ("--arch", "arch", None),
    ("--epochs", "epochs", None),
    ("--pretrained", "pretrained", None),
    ("--input-scale", "input_scale", None),
    ("--chunk-images", "chunk_images", 64),
    ("--cache", "cache", False),
    ("--max-train", "notes.max_train", None),
    ("--max-val", "notes.max_val", None),
    ("--lr-head", "lr_head", 1e-3),
    ("--lr-all", "lr_all", 1e-4),
    ("--batch-size", "batch_size", 32),
    ("--seed", "seed", 0),
    ("--amp", "amp", False),
    ("--cosine", "cosine", False),
    ("--device", "device", "auto"),
)
#: Options a new run cannot do without.
REQUIRED = ("--data", "--task", "--arch", "--epochs")


def parse_epochs(text: str) -> tuple[int, int]:
    """Parse ``"HEAD+ALL"`` (e.g. ``"500+500"``) or ``"N"`` (all weights only).

    Raises:
        TrainingDataError: Not two non-negative integers, or no epoch at all.
    """
    parts = str(text).split("+")
    try:
        values = [int(p) for p in parts]
    except ValueError:
        values = []
    if len(parts) == 1 and values:
        values = [0, values[0]]
    if len(values) != 2 or min(values) < 0 or sum(values) == 0:
        raise TrainingDataError(f"epochs must be HEAD+ALL, two non-negative integers with at "
                                f"least one epoch (e.g. 500+500), got {text!r}")
    return values[0], values[1]


def absolute_path(path: str | os.PathLike) -> str:
    """Return a path as an absolute one (``~`` expanded, relative to the working directory)."""
    return os.path.abspath(os.path.expanduser(os.fspath(path)))


def check_output_folder(out: str | os.PathLike, option: str = "--out") -> Path:
    """Fail unless a run's output folder exists as a writable folder or can be created.

    Writability is tried for real (:func:`twin.arguments.can_create_in`): ``os.access`` says
    yes to root everywhere.

    Raises:
        OutputError: ``out`` is a file, a name the system refuses, or its nearest existing
            parent is not a writable folder.
    """
    folder = Path(out).expanduser()
    try:
        if folder.exists():
            if not folder.is_dir():
                raise OutputError(f"{option} {out}: not a folder")
            if not can_create_in(folder):
                raise OutputError(f"{option} {out}: the folder is not writable")
            return folder
        existing = folder.absolute().parent
        while not existing.exists():
            existing = existing.parent
        if not can_create_in(existing):
            raise OutputError(f"{option} {out}: cannot create it, {existing} is not a writable "
                              f"folder")
    except OutputError:
        raise
    except OSError as exc:  # a name the system refuses (too long, say)
        raise OutputError(f"{option} {out}: {exc.strerror or exc}") from None
    return folder


def check_input_folder(path: str | os.PathLike, option: str) -> Path:
    """Fail unless an input folder exists.

    Raises:
        TrainingDataError: ``path`` is not there or is not a folder.
    """
    folder = Path(path).expanduser()
    try:
        if not folder.is_dir():
            what = "not a folder" if folder.exists() else "no such folder"
            raise TrainingDataError(f"{option} {path}: {what}")
    except OSError as exc:  # a name the system refuses (too long, say)
        raise TrainingDataError(f"{option} {path}: {exc.strerror or exc}") from None
    return folder


def _get(config: dict, key: str):
    if key == "epochs":
        return config.get("epochs_head", 0), config.get("epochs_all", 1)
    if key.startswith("notes."):
        return config.get("notes", {}).get(key[len("notes."):])
    return config.get(key)


def _show(key: str, value) -> str:
    if key == "epochs":
        return f"{value[0]}+{value[1]}"
    return "not given" if value is None else str(value)


def _comparable(key: str, value):
    """A value as it is compared: paths absolute (a saved relative one from the working folder)."""
    if value is None:
        return None
    if key == "notes.data" or (key == "pretrained" and value != "imagenet"):
        return absolute_path(value)
    if key == "epochs":
        return tuple(int(v) for v in value)
    return value


def read_saved_config(out: str | os.PathLike) -> dict:
    """Return the saved settings of the run in ``out`` (``config.json``).

    Raises:
        TrainOptionError: ``out`` holds no run to resume, or its ``config.json`` is unreadable.
    """
    path = Path(out) / CONFIG_FILE
    if not path.is_file():
        raise TrainOptionError(f"--resume: {out} holds no training run to resume (no "
                               f"{CONFIG_FILE}); start it without --resume")
    try:
        saved = json.loads(path.read_text())
        if not isinstance(saved, dict):
            raise ValueError("not a JSON object")
    except (OSError, ValueError) as exc:
        raise TrainOptionError(f"--resume: cannot read {path}: {exc}") from None
    return saved


def train_config_dict(args: argparse.Namespace) -> dict:
    """Check ``twin train``'s options and return the run's settings (a ``TrainConfig`` dict).

    Every check here is cheap and comes before torch is imported: the output folder can be
    written, a new run has its required options and does not overwrite a run already in ``--out``,
    a resumed run is given no option that differs from its saved one, and the data set folder is
    there. ``args`` holds None for every option not given (``--epochs`` as its (head, all) pair).

    Returns:
        For a new run, its settings (data folder and weights file absolute); for ``--resume``,
        the saved settings unchanged (the saved state was made with exactly these).

    Raises:
        OutputError: ``--out`` cannot be written.
        TrainOptionError: A missing option, a run already in ``--out``, nothing to resume, or a
            given option that differs from the saved run's.
        TrainingDataError: The data set folder is not there.
    """
    out = check_output_folder(args.out)
    given = {}
    for option, key, _ in TRAIN_OPTIONS:
        value = getattr(args, option[2:].replace("-", "_"))
        if value is not None:
            given[option] = (key, value)
    if args.resume:
        config = read_saved_config(out)
        for option, (key, value) in given.items():
            saved = _get(config, key)
            if _comparable(key, value) != _comparable(key, saved):
                raise TrainOptionError(
                    f"{option}: the run in {args.out} was made with {_show(key, saved)}, not "
                    f"{_show(key, value)} (leave {option} out to resume it as it was saved)")
        data = _get(config, "notes.data")
        if data is None:
            raise TrainOptionError(f"{Path(out) / CONFIG_FILE} names no data set folder")
        check_input_folder(data, "the run's data set folder")
        return config
    missing = [option for option in REQUIRED if option not in given]
    if missing:
        raise TrainOptionError("train: the following arguments are required for a new run "
                               "(without --resume): "
                               + ", ".join(missing))
    if (out / STATE_FILE).exists():
        raise TrainOptionError(f"{args.out} already holds a training run: pass --resume to "
                               f"continue it, or choose another --out")
    check_input_folder(args.data, "--data")
    pretrained = given.get("--pretrained", (None, None))[1]
    if pretrained not in (None, "imagenet") and not Path(pretrained).expanduser().is_file():
        raise TrainOptionError(f"--pretrained {pretrained}: no such file (give 'imagenet' or a "
                               f"state-dict file)")
    config = {"notes": {}}
    for option, key, default in TRAIN_OPTIONS:
        value = given[option][1] if option in given else default
        if key == "notes.data" or (key == "pretrained" and value not in (None, "imagenet")):
            value = absolute_path(value)
        if key == "epochs":
            config["epochs_head"], config["epochs_all"] = (int(v) for v in value)
        elif key.startswith("notes."):
            config["notes"][key[len("notes."):]] = value
        else:
            config[key] = value
    return config
