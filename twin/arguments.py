"""Argument helpers of the ``twin`` command line, shared by every subcommand module.

The subcommand modules (``twin/*/commands.py``) import these; none of them imports
:mod:`twin.cli`, which only assembles the parser and runs it. Nothing here imports more than the
standard library and :mod:`twin.errors`, so argument errors come before any heavy import.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

from twin.errors import OutputError
from twin.files import write_json_atomic


def _whole_number(text: str, least: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < least:
        raise argparse.ArgumentTypeError(f"must be at least {least}, got {value}")
    return value


def positive_int(text: str) -> int:
    """argparse type: a whole number of at least 1."""
    return _whole_number(text, 1)


def non_negative_float(text: str) -> float:
    """argparse type: a finite number of at least 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value


def non_negative_int(text: str) -> int:
    """argparse type: a whole number of at least 0."""
    return _whole_number(text, 0)


def positive_float(text: str) -> float:
    """argparse type: a finite number above 0."""
    value = non_negative_float(text)
    if value == 0:
        raise argparse.ArgumentTypeError(f"must be above 0, got {text!r}")
    return value


def add_panda_argument(parser: argparse.ArgumentParser) -> None:
    """Add the ``--panda DIR`` option that every scene-building subcommand takes."""
    parser.add_argument("--panda", metavar="DIR", default=None,
                        help="a Menagerie franka_emika_panda folder (default: cache / registry)")


def _nearest_existing(path: Path) -> Path:
    existing = path
    while not existing.exists():
        existing = existing.parent
    return existing


def can_create_in(folder: Path) -> bool:
    """Whether a file can be created in a folder: tried for real (``os.access`` says yes to
    root everywhere, /proc and /sys included); the probe leaves nothing behind."""
    if not folder.is_dir() or not os.access(folder, os.W_OK | os.X_OK):
        return False
    try:
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


def check_writable(path: str | os.PathLike) -> None:
    """Fail before the expensive work if an output file cannot be created.

    Raises:
        OutputError: If ``path`` is a folder, its name is unusable (too long, say), or its
            nearest existing parent is not a folder a file can be created in.
    """
    out = Path(path)
    try:
        if out.is_dir():
            raise OutputError(f"cannot write {out}: it is a directory")
        existing = _nearest_existing(out.parent if str(out.parent) else Path("."))
        writable = can_create_in(existing)
    except OutputError:
        raise
    except OSError as exc:  # a name the system refuses (too long, say)
        raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None
    if not writable:
        raise OutputError(f"cannot write {out}: {existing} is not a writable directory")


def check_writable_dir(path: str | os.PathLike) -> None:
    """Fail before the expensive work if an output folder cannot be created or written into.

    Raises:
        OutputError: If ``path`` is a file, or its nearest existing parent (itself, if it
            exists) is not a writable folder.
    """
    out = Path(path)
    try:
        if out.exists() and not out.is_dir():
            raise OutputError(f"cannot write into {out}: it is a file, not a folder")
        existing = _nearest_existing(out)
        writable = can_create_in(existing)
    except OutputError:
        raise
    except OSError as exc:  # a name the system refuses (too long, say)
        raise OutputError(f"cannot write into {out}: {exc.strerror or exc}") from None
    if not writable:
        raise OutputError(f"cannot write into {out}: {existing} is not a writable folder")


def write_json(path: str | os.PathLike, record: dict) -> None:
    """Write a JSON report (indented, final newline), creating the parent folder.

    Raises:
        OutputError: If the file cannot be written.
    """
    out = Path(path)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        write_json_atomic(out, record, indent=2, fsync=False)
    except OSError as exc:
        raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None
