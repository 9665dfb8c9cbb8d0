"""Training and fine-tuning of the occupancy and piece classifiers (torch).

Modules: :mod:`~twin.train.models` (architectures with optional ImageNet weights, the heads of
phase 1), :mod:`~twin.train.transforms` (Table B1 augmentation, input sizes),
:mod:`~twin.train.data` (crops streamed from the shards), :mod:`~twin.train.trainer`
(two-phase loop, resume), :mod:`~twin.train.distributed` (the loop under torchrun:
DistributedDataParallel, each rank's share of the data), :mod:`~twin.train.cpu` (whether bf16 autocast pays on this CPU),
:mod:`~twin.train.checkpoint` (writing state dict + JSON),
:mod:`~twin.train.evaluate` (accuracy, confusion matrix), :mod:`~twin.train.finetune` (the
supplement's protocol), :mod:`~twin.train.options` (the commands' options, checked before torch
loads; ``--resume`` against the saved run), :mod:`~twin.train.commands` (``twin train``,
``twin finetune``).

What inference needs lives in :mod:`twin.perception`, below training: the tasks
(:mod:`~twin.perception.tasks`), the architectures by name (:mod:`~twin.perception.networks`),
crop preparation (:mod:`~twin.perception.network_input`) and reading checkpoints
(:mod:`~twin.perception.classifier`).
"""

from twin.perception.triton_guard import keep_triton_off_mesa_llvm

keep_triton_off_mesa_llvm()
