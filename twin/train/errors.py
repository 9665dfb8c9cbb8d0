"""Typed exceptions of training, fine-tuning and checkpoints."""

from twin.errors import TwinError


class UnknownArchitectureError(TwinError, ValueError):
    """An architecture name that :mod:`twin.train.models` does not know."""


class CheckpointError(TwinError, OSError):
    """A checkpoint folder that is missing, incomplete, corrupt or of another format."""


class TrainingDataError(TwinError, ValueError):
    """Training or evaluation data that cannot be used (empty split, unknown task, no crops)."""


class PretrainedWeightsError(TwinError, OSError):
    """ImageNet weights that were asked for but cannot be had (no local file, no cache)."""


class TrainingDivergedError(TwinError, ArithmeticError):
    """The training loss became NaN or infinite (the run's last saved state is kept)."""
