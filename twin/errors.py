"""Typed exceptions of chess-twin.

Every error that a user can cause (bad input, a missing file or model) derives from
:class:`TwinError`; the command line prints its message on one line and exits non-zero.
"""


class TwinError(Exception):
    """Base class of every error chess-twin raises on purpose."""


class InvalidFenError(TwinError, ValueError):
    """A FEN string that python-chess cannot parse or that describes no usable position."""


class PandaModelNotFoundError(TwinError, FileNotFoundError):
    """The Panda MJCF model is neither at the given path nor in the cache, nor obtainable."""


class UnknownViewError(TwinError, ValueError):
    """A camera view name that the scene does not have."""


class OutputError(TwinError, OSError):
    """An output path that cannot be written."""
