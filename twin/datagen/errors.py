"""Errors of the synthetic data generator; each is a :class:`twin.errors.TwinError`."""

from __future__ import annotations

from twin.errors import OutputError, TwinError


class DatagenError(TwinError):
    """Base class of the generator's user errors."""


class PgnError(DatagenError, ValueError):
    """A PGN file that is missing, unreadable or holds no game python-chess can parse."""


class NotEnoughPositionsError(DatagenError, ValueError):
    """Fewer distinct usable positions than the data set asks for."""


class DatasetDirError(DatagenError, OutputError):
    """An output folder that holds something else, or a data set made with other settings."""


class DiskFullError(DatagenError, OutputError):
    """The disk filled up while writing; every shard completed before is kept."""


class DatasetError(DatagenError, ValueError):
    """A data set folder that cannot be read (no manifest, wrong format, missing shard)."""
