"""Errors of the synthetic data generator; each is a :class:`twin.errors.TwinError`.

A PGN file that cannot be read raises the PGN reader's own :class:`twin.core.pgn.PgnError`.
"""

from __future__ import annotations

from twin.errors import OutputError, TwinError

__all__ = ["DatagenError", "NotEnoughPositionsError", "DatasetDirError",
           "DiskFullError", "DatasetError", "RealSetError"]


class DatagenError(TwinError):
    """Base class of the generator's user errors."""


class NotEnoughPositionsError(DatagenError, ValueError):
    """Fewer distinct usable positions than the data set asks for."""


class DatasetDirError(DatagenError, OutputError):
    """An output folder that holds something else, or a data set made with other settings."""


class DiskFullError(DatagenError, OutputError):
    """The disk filled up while writing; every shard completed before is kept."""


class DatasetError(DatagenError, ValueError):
    """A data set folder that cannot be read (no manifest, wrong format, missing shard)."""


class RealSetError(DatagenError, ValueError):
    """An argument of a real-set render that cannot be used (image names, game numbers, size)."""


class UnknownDomainError(DatagenError, ValueError):
    """A ``--domain`` that is not one of :data:`twin.datagen.domains.DOMAINS`."""
