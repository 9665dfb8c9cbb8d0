"""``twin train`` and ``twin finetune``: the classifiers' command lines.

Every option is checked (:mod:`twin.train.options`) before torch is imported: argument errors,
missing input folders, an output folder that cannot be written and a ``--resume`` whose options
differ from the saved run's are reported at once, as one line.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from twin.arguments import non_negative_int, positive_float, positive_int
from twin.errors import TwinError
from twin.perception.errors import CheckpointError
from twin.train.errors import TrainOptionError


def _epochs(text: str) -> tuple[int, int]:
    from twin.train.options import parse_epochs

    try:
        return parse_epochs(text)
    except TwinError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _common(p: argparse.ArgumentParser, resumed: str, epochs_required: bool) -> None:
    # Options default to None here, so that --resume can tell those given from those not given;
    # the defaults the help names are filled in by the command (train: twin.train.options).
    p.add_argument("--out", required=True, metavar="DIR",
                   help="output folder of the run (checked writable before anything starts)")
    p.add_argument("--epochs", type=_epochs, default=None, required=epochs_required,
                   metavar="HEAD+ALL",
                   help="epochs of phase 1 (head only) and phase 2 (all weights), e.g. 500+500")
    p.add_argument("--lr-head", type=positive_float, default=None,
                   help="phase 1 learning rate (1e-3)")
    p.add_argument("--lr-all", type=positive_float, default=None,
                   help="phase 2 learning rate (1e-4)")
    p.add_argument("--batch-size", type=positive_int, default=None, metavar="N",
                   help="crops per step (32)")
    p.add_argument("--seed", type=non_negative_int, default=None,
                   help="seed of every random draw (0)")
    p.add_argument("--amp", action="store_true", default=None,
                   help="bf16 autocast (faster on GPUs and on CPUs with AMX or AVX512-BF16; "
                        "slower on others, where a warning says so)")
    p.add_argument("--cosine", action="store_true", default=None,
                   help="decay each phase's learning rate along a half cosine (default: constant)")
    p.add_argument("--device", choices=("auto", "cpu", "cuda"), default=None,
                   help="where to train (auto)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out; " + resumed)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def register(subparsers) -> None:
    """Add the ``train`` and ``finetune`` subcommands."""
    from twin.perception.tasks import ARCHITECTURE_NAMES

    p = subparsers.add_parser(
        "train", help="train an occupancy or piece classifier on a synthetic data set",
        description="Train a classifier on a data set made by 'twin datagen': crops streamed from "
        "its HDF5 shards, the Table B1 augmentation, two phases (head, then all), validation on "
        "the val split each epoch, the best checkpoint kept in OUT/best. Resumable with --resume: "
        "--data, --task, --arch and --epochs are required for a new run only.")
    p.add_argument("--data", metavar="DIR",
                   help="data set folder (stored as an absolute path, so that the run can be "
                        "resumed from any working directory)")
    p.add_argument("--task", choices=("occupancy", "piece"))
    p.add_argument("--arch", choices=ARCHITECTURE_NAMES,
                   help="paper: resnet34 (occupancy), inception_v3 (piece); fast: resnet18, "
                   "mobilenet_v3_small")
    p.add_argument("--pretrained", default=None, metavar="imagenet|FILE",
                   help="start from ImageNet weights: torchvision's (cache/download) or a local "
                   "state-dict file (default: from scratch)")
    p.add_argument("--input-scale", type=positive_float, default=None, metavar="S",
                   help="network input as a share of the crop size (default: the arch's)")
    p.add_argument("--chunk-images", type=positive_int, default=None, metavar="N",
                   help="images decoded per chunk; the unit of resume (default 64)")
    p.add_argument("--cache", action="store_true", default=None,
                   help="keep the training crops in memory after the first epoch (if RAM allows)")
    p.add_argument("--max-train", type=positive_int, default=None, metavar="N",
                   help="use only the first N training images")
    p.add_argument("--max-val", type=positive_int, default=None, metavar="N",
                   help="use only the first N validation images")
    _common(p, "the options not given are the saved run's, and one given with another value "
               "than the saved one is refused", epochs_required=False)
    p.set_defaults(func=_cmd_train)

    f = subparsers.add_parser(
        "finetune", help="fine-tune a checkpoint on a piece-square set (the paper's protocol), "
        "or both classifiers on labelled photos (--photos)",
        description="With --data and --base: fine-tune on the piece-square set (twin datagen "
        "piece-square, or real photos named img_C{c}_R{r}_r{k}.png): the key squares' sub-images "
        "train, the rest is cut 20:80 into validation and test; the best checkpoint is evaluated "
        "on the test set, on S and, with --game, on G. With --photos: fine-tune both classifiers "
        "(--models, default the shipped ones) on a handful of labelled photos in chesscog's "
        "layout (NAME.png with NAME.json: fen, corners), some held out and read before and after.")
    f.add_argument("--data", default=None, metavar="DIR", help="piece-square photo folder")
    f.add_argument("--base", default=None, metavar="CHECKPOINT", help="checkpoint to start from")
    f.add_argument("--photos", default=None, metavar="DIR",
                   help="labelled photos in chesscog's layout (instead of --data and --base)")
    f.add_argument("--models", default=None, metavar="DIR",
                   help="with --photos: the classifiers to start from (default: the shipped)")
    f.add_argument("--holdout", type=positive_int, default=None, metavar="N",
                   help="with --photos: photos held out to read before and after (a third)")
    f.add_argument("--key-squares", choices=("3x3", "4x4"), default="4x4")
    f.add_argument("--train-set", choices=("d", "d+r", "d+rr"), default="d")
    f.add_argument("--game", default=None, metavar="DIR",
                   help="game set folder (twin datagen game) to test on as well")
    _common(f, "give it the run's own options", epochs_required=True)
    f.set_defaults(func=_cmd_finetune)


def _print(summary: dict, as_json: bool, lines: list[str]) -> None:
    if as_json:
        print(json.dumps(summary, indent=2))
    else:
        print("\n".join(lines))


def _cmd_train(args: argparse.Namespace) -> int:
    from twin.train.options import train_config_dict

    settings = train_config_dict(args)  # every check before torch is imported
    from twin.train.trainer import TrainConfig, train_on_dataset

    try:
        cfg = TrainConfig.from_dict(settings)
    except (TypeError, ValueError, KeyError) as exc:  # a damaged config.json of a resumed run
        raise TrainOptionError(f"{Path(args.out) / 'config.json'} does not describe a training "
                               f"run: {exc}") from None
    summary = train_on_dataset(cfg, args.out, resume=args.resume, progress=not args.no_progress)
    from twin.train.distributed import from_environment

    if not from_environment().is_main:  # under torchrun, rank 0 alone reports the run
        return 0
    best = summary["best"]
    _print(summary, args.json, [
        f"{cfg.task} {cfg.arch}: {len(summary['history'])} epochs, {summary['seconds_training']:.0f} s "
        f"training; best epoch {best['epoch']} with validation accuracy {best['val_accuracy']:.4%}",
        f"checkpoint: {Path(args.out) / 'best'}  (metrics.json, curves.png, confusion_val.png beside it)"])
    return 0


def _cmd_finetune(args: argparse.Namespace) -> int:
    from twin.train.options import TRAIN_OPTIONS, check_input_folder, check_output_folder

    if int(os.environ.get("WORLD_SIZE", "1") or 1) > 1:  # N copies would write one folder
        raise TrainOptionError("twin finetune runs in one process: start it without torchrun "
                               "(twin train runs under torchrun)")
    check_output_folder(args.out)  # every check before torch is imported
    if args.photos is not None:
        return _finetune_photos(args)
    if args.data is None or args.base is None:
        raise TrainOptionError("twin finetune needs --data and --base (a piece-square set), "
                               "or --photos (labelled photos)")
    if args.models is not None or args.holdout is not None:
        raise TrainOptionError("--models and --holdout belong to --photos")
    check_input_folder(args.data, "--data")
    if args.game is not None:
        check_input_folder(args.game, "--game")
    if not Path(args.base).exists():
        raise CheckpointError(f"--base {args.base}: not a checkpoint (no such folder)")
    from twin.train.finetune import finetune

    # The options not given take twin train's defaults.
    given = {key: getattr(args, key) for _, key, _ in TRAIN_OPTIONS if hasattr(args, key)}
    common = {key: default if given.get(key) is None else given[key]
              for _, key, default in TRAIN_OPTIONS
              if key in ("seed", "batch_size", "lr_head", "lr_all", "amp", "cosine", "device")}
    r = finetune(args.data, args.base, args.out, key_squares=args.key_squares,
                 train_set=args.train_set, epochs=args.epochs, game=args.game, **common,
                 resume=args.resume, progress=not args.no_progress)
    acc = lambda k: "-" if not r.get(k) else f"{r[k]['accuracy']:.4%}"  # noqa: E731
    _print(r, args.json, [
        f"fine-tuned {r['task']} {r['arch']} on {r['key_squares']} key squares, set {r['train_set']}, "
        f"epochs {r['epochs'][0]}+{r['epochs'][1]} ({r['sizes']['train']} training crops)",
        f"accuracy: test {acc('test')}  S {acc('S')}  G {acc('G')}  "
        f"(before fine-tuning, test {r['test_before']['accuracy']:.4%})" if r.get("test_before")
        else f"accuracy: test {acc('test')}  S {acc('S')}  G {acc('G')}",
        f"results: {args.out}/results.json"])
    return 0


def _finetune_photos(args: argparse.Namespace) -> int:
    from twin.train.options import check_input_folder

    for name in ("data", "base", "game"):
        if getattr(args, name) is not None:
            raise TrainOptionError(f"--{name} does not go with --photos")
    if args.resume:
        raise TrainOptionError("--resume does not go with --photos: a few photos train in "
                               "minutes; start again in a new --out")
    check_input_folder(args.photos, "--photos")
    from twin.train.photo_finetune import finetune_photos

    defaults = {"seed": 0, "batch_size": 32, "lr_head": 1e-3, "lr_all": 1e-4, "device": "auto"}
    given = {k: d if getattr(args, k, None) is None else getattr(args, k)
             for k, d in defaults.items()}
    r = finetune_photos(args.photos, args.out, models=args.models, holdout=args.holdout,
                        epochs=args.epochs, progress=not args.no_progress, **given)

    def line(when: str) -> str:
        read = r[when]["read"]
        return (f"{when:6s}: squares {read['valid']['squares']:.2%} / boards "
                f"{read['valid']['boards']:.0%} (valid decoder), {read['argmax']['squares']:.2%}"
                f" / {read['argmax']['boards']:.0%} (argmax); occupancy crops "
                f"{r[when]['occupancy']['accuracy']:.2%}, piece crops "
                f"{r[when]['piece']['accuracy']:.2%}")

    _print(r, args.json, [
        f"fine-tuned both classifiers on {len(r['train'])} photos, epochs "
        f"{r['epochs'][0]}+{r['epochs'][1]}; held out: {', '.join(r['held_out'])}",
        line("before"), line("after"),
        f"models: {args.out} (--models {args.out}); results: {args.out}/results.json"])
    return 0

