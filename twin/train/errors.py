"""Typed exceptions of training and fine-tuning (those of checkpoints, tasks and architectures,
which loading raises too, are in :mod:`twin.perception.errors`)."""

from twin.errors import TwinError


class PretrainedWeightsError(TwinError, OSError):
    """ImageNet weights that were asked for but cannot be had (no local file, no cache)."""


class TrainingDivergedError(TwinError, ArithmeticError):
    """The training loss became NaN or infinite (the run's last saved state is kept)."""


class TrainOptionError(TwinError, ValueError):
    """Options of ``twin train`` that cannot make a run: a required one missing, a run already in
    the output folder, nothing to resume, or a resumed run given a setting other than its own."""


class ExportError(TwinError, ValueError):
    """A ``twin models export`` that cannot be made: an output folder inside the runs it reads."""
