"""Training and fine-tuning of the occupancy and piece classifiers (torch).

Modules: :mod:`~twin.train.tasks` (classes and crops of each task), :mod:`~twin.train.models`
(architectures by name), :mod:`~twin.train.transforms` (crop preparation, Table B1
augmentation), :mod:`~twin.train.data` (crops streamed from the shards), :mod:`~twin.train.trainer`
(two-phase loop, resume), :mod:`~twin.train.checkpoint` (state dict + JSON),
:mod:`~twin.train.evaluate` (accuracy, confusion matrix), :mod:`~twin.train.finetune` (the
supplement's protocol), :mod:`~twin.train.commands` (``twin train``, ``twin finetune``).
"""
