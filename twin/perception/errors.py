"""Typed exceptions of perception: the classifiers' checkpoints, tasks and architectures; photo sets."""

from twin.errors import TwinError


class UnknownArchitectureError(TwinError, ValueError):
    """An architecture name that :mod:`twin.perception.networks` does not know."""


class CheckpointError(TwinError, OSError):
    """A checkpoint folder that is missing, incomplete, corrupt or of another format."""


class TrainingDataError(TwinError, ValueError):
    """Training or evaluation data that cannot be used (empty split, unknown task, no crops)."""


class PhotoSetError(TwinError, ValueError):
    """A photo folder that cannot be read: no photos, bad labels or cameras, a missing photo, no
    way to find the board in a photo."""


class SampleError(TwinError, ValueError):
    """A data-set sample that cannot be read for recognition: no data set or export in the
    folder, an index out of range, a missing or damaged shard, a label file without its camera."""
