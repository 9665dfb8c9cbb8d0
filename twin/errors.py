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


class IllegalMoveError(TwinError, ValueError):
    """A chess move that is not legal in the position it is meant for."""


class MoveCodeError(TwinError, ValueError):
    """A robot move code (UCI move + five 0/1 flags) that cannot be parsed."""


class PlanError(TwinError, ValueError):
    """A sequence of robot steps that does not fit the board it is applied to."""


class MarkersNotFoundError(TwinError, RuntimeError):
    """Fewer than the board's four ArUco markers were seen; the message names the missing ids."""


class InconsistentMarkersError(TwinError, RuntimeError):
    """Marker positions that no flat board of the known size explains (distances, heights, fit)."""


class BoardNotInViewError(TwinError, RuntimeError):
    """A camera view that does not contain the board (no marker seen, or board outside the image)."""


class RecognitionInputError(TwinError, ValueError):
    """Recognition input that cannot be read: an unparsable piece placement, or probability
    arrays of the wrong shape or with values outside [0, 1]."""


class CameraRecordError(TwinError, ValueError):
    """A camera record (``K``, ``T_world_cam``, ``board_pose``) with a missing or malformed field;
    the message names the file or argument it came from."""


class FigureDataError(TwinError, ValueError):
    """Records a figure cannot be drawn from (none, or without the fields it plots); the message
    names the figure and what is missing."""
