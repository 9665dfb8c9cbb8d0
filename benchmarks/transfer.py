"""Benchmark: recognition across domains, zero-shot and after few-shot adaptation.

Two sources of photos, each read by the shipped classifiers as they are (zero-shot), then again
after ``twin finetune --photos`` has adapted them on a few of the photos (few-shot):

* ``--real DIR``: any folder of labelled photos a user gives, in chesscog's layout (``NAME.jpg``
  beside ``NAME.json`` with ``fen`` and the four ``corners``, see
  :mod:`twin.train.photo_finetune`); ``--shots K`` of them (default 2, as chesscog adapts on two
  photos) are fine-tuned on, the rest held out. Writes ``benchmarks/results/transfer_DIRNAME.json``
  (``--out`` to choose).
* without ``--real``: the twin's rendered cross-domain set (below), written to
  ``benchmarks/results/transfer.json``.

No real photo set can be downloaded here, so the rendered "photos" are the twin's renders of a domain
its training set does not use (:data:`CLUB_SET`): a green vinyl club board (the board's
material tinted green; the training tints are warm) with glossy pieces (specular and shininess
beyond the training ranges), pushed towards what a phone makes of it (:func:`phone_processing`:
a warm white balance, a gamma, a blur and a downscale, strong JPEG compression). Positions of Fischer's games (``--seed``, not the training set's 7) are
rendered from the ready view, processed, saved with chesscog-style labels (fen, the corners
unordered), and ``twin finetune --photos`` fine-tunes the shipped classifiers on some of them,
holding ``--holdout`` out, which it reads before and after. Prints the figures and writes
``benchmarks/results/transfer.json``.

Run: ``python benchmarks/transfer.py --photos 16 --holdout 6`` (the rendered set, a few
minutes), ``python benchmarks/transfer.py --real ~/my_board_photos --shots 2`` (a user's photos).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import twin  # noqa: F401  (sets MUJOCO_GL)

RESULTS = Path(__file__).resolve().parent / "results"
DEFAULT_OUT = RESULTS / "transfer.json"
PGN = Path(__file__).resolve().parents[2] / "shared" / "data" / "fischer.pgn"
#: The materials of the club set: (rgba, specular, shininess) per scene material.
CLUB_SET = {"board": ((0.55, 0.95, 0.55, 1.0), 0.5, 0.7),
            "piece_white": ((0.95, 0.92, 0.80, 1.0), 0.9, 0.95),
            "piece_black": ((0.04, 0.04, 0.04, 1.0), 0.9, 0.95)}
#: The processing (a stand-in for a phone's photo of a board under indoor light).
PROCESSING = {"white_balance_rgb": (1.25, 1.0, 0.72), "gamma": 0.8, "blur_sigma_px": 1.5,
              "downscale": 0.4, "jpeg_quality": 30}


def phone_processing(image: np.ndarray, p: dict = PROCESSING) -> np.ndarray:
    """Return an RGB image as the processing in ``p`` leaves it (see the module docstring)."""
    import cv2

    x = image.astype(np.float32) / 255.0 * np.asarray(p["white_balance_rgb"], np.float32)
    x = np.clip(x, 0.0, 1.0) ** p["gamma"]
    x = cv2.GaussianBlur(x, (0, 0), p["blur_sigma_px"])
    h, w = image.shape[:2]
    small = cv2.resize(x, (int(w * p["downscale"]), int(h * p["downscale"])),
                       interpolation=cv2.INTER_AREA)
    x = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    bgr = (np.clip(x, 0.0, 1.0) * 255).astype(np.uint8)[:, :, ::-1]
    ok, data = cv2.imencode(".jpg", bgr, [cv2.IMWRITE_JPEG_QUALITY, p["jpeg_quality"]])
    return cv2.imdecode(data, cv2.IMREAD_COLOR)[:, :, ::-1]


def make_photos(folder: Path, count: int, seed: int, pgn: str, size: tuple[int, int]) -> None:
    """Render, process and label ``count`` positions into ``folder``."""
    import cv2

    from twin.datagen.positions import dataset_positions
    from twin.perception.projection import project_board
    from twin.scenes.builder import build_scene
    from twin.scenes.render import SceneRenderer, extrinsics, intrinsics

    rng = np.random.default_rng(seed)
    width, height = size
    for i, position in enumerate(dataset_positions(count, seed, pgn)):
        scene = build_scene(fen=position.fen, seed=seed + i)
        for name, (rgba, specular, shininess) in CLUB_SET.items():
            mat = scene.model.mat(name).id
            scene.model.mat_rgba[mat] = rgba
            scene.model.mat_specular[mat] = specular
            scene.model.mat_shininess[mat] = shininess
        with SceneRenderer(scene) as renderer:
            image = renderer.render("ready", width, height)
        K = intrinsics(scene, "ready", width, height).matrix()
        corners = np.asarray(project_board(scene.config.board_pose, K,
                                           extrinsics(scene, "ready")).corners_px)
        photo = phone_processing(image)
        cv2.imwrite(str(folder / f"photo{i:03d}.jpg"), photo[:, :, ::-1],
                    [cv2.IMWRITE_JPEG_QUALITY, 95])
        (folder / f"photo{i:03d}.json").write_text(json.dumps(
            {"fen": position.fen, "corners": corners[rng.permutation(4)].tolist(),
             "white_turn": True}))
        print(f"  photo {i + 1}/{count}", flush=True)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--real", default=None, metavar="DIR",
                   help="a folder of labelled photos (chesscog's layout) instead of the "
                        "rendered set")
    p.add_argument("--shots", type=int, default=2,
                   help="with --real: photos fine-tuned on (the rest are held out; default 2)")
    p.add_argument("--photos", type=int, default=16, help="rendered photos (default 16)")
    p.add_argument("--holdout", type=int, default=6, help="rendered photos held out (default 6)")
    p.add_argument("--epochs", default="2+4", help="HEAD+ALL (2+4)")
    p.add_argument("--seed", type=int, default=99)
    p.add_argument("--size", default="1920x1080")
    p.add_argument("--pgn", default=str(PGN))
    p.add_argument("--work", default="/tmp/transfer", help="photos and runs (scratch)")
    p.add_argument("--models", default=None, help="base models (default: the shipped ones)")
    p.add_argument("--out", default=None,
                   help="result JSON (default: results/transfer.json, or "
                        "results/transfer_DIRNAME.json with --real)")
    args = p.parse_args(argv)
    if args.real is not None:
        return _real(args)
    if not Path(args.pgn).is_file():
        print(f"transfer.py: error: no PGN file {args.pgn}", file=sys.stderr)
        return 2
    if not 1 <= args.holdout < args.photos:
        print("transfer.py: error: --holdout must be at least 1 and below --photos",
              file=sys.stderr)
        return 2
    from twin.files import write_json_atomic
    from twin.machine import commit, machine_info
    from twin.train.options import parse_epochs
    from twin.train.photo_finetune import finetune_photos

    epochs = parse_epochs(args.epochs)
    size = tuple(int(v) for v in args.size.split("x"))
    work = Path(args.work)
    photos, runs = work / "photos", work / "adapted"
    photos.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    if len(list(photos.glob("*.json"))) != args.photos:
        make_photos(photos, args.photos, args.seed, args.pgn, size)
    rendered = time.perf_counter() - start
    if runs.exists():
        import shutil

        shutil.rmtree(runs)
    r = finetune_photos(photos, runs, models=args.models, holdout=args.holdout, epochs=epochs,
                        seed=args.seed, progress=False)
    result = {"benchmark": "transfer", "source": "rendered", "machine": machine_info(),
              "commit": commit(), "command": sys.argv,
              "materials": CLUB_SET, "processing": PROCESSING, "photos": args.photos,
              "holdout": args.holdout,
              "size": list(size), "epochs": list(epochs), "seed": args.seed,
              **_figures(r),
              "seconds": {"photos": round(rendered, 1),
                          "finetune": round(time.perf_counter() - start - rendered, 1)}}
    out = Path(args.out) if args.out else DEFAULT_OUT
    write_json_atomic(out, result)
    print(f"wrote {out}")
    return 0


def _figures(r: dict) -> dict:
    """Print and return the zero-shot (before) and few-shot (after) figures of a fine-tuning."""
    for when, name in (("before", "zero-shot"), ("after", "few-shot")):
        read = r[when]["read"]
        print(f"{name:9s}: squares {read['valid']['squares']:.2%}, boards "
              f"{read['valid']['boards']:.0%} (valid); {read['argmax']['squares']:.2%}, "
              f"{read['argmax']['boards']:.0%} (argmax); occupancy crops "
              f"{r[when]['occupancy']['accuracy']:.2%}, piece crops "
              f"{r[when]['piece']['accuracy']:.2%}")
    return {"train": r["train"], "held_out": r["held_out"], "sizes": r["sizes"],
            "before": r["before"], "after": r["after"],
            "zero_shot_squares": r["before"]["read"]["valid"]["squares"],
            "few_shot_squares": r["after"]["read"]["valid"]["squares"]}


def _real(args: argparse.Namespace) -> int:
    """A user's folder of labelled photos: zero-shot, then fine-tuned on ``--shots`` of them."""
    import shutil

    from twin.errors import TwinError
    from twin.files import write_json_atomic
    from twin.machine import commit, machine_info
    from twin.train.options import parse_epochs
    from twin.train.photo_finetune import finetune_photos, read_labelled_photos

    folder = Path(args.real).expanduser()
    try:
        count = len(read_labelled_photos(folder))
        if not 1 <= args.shots < count:
            raise TwinError(f"--shots must be at least 1 and below the {count} photos of "
                            f"{folder}, got {args.shots}")
        epochs = parse_epochs(args.epochs)
        runs = Path(args.work) / f"real_{folder.name}"
        if runs.exists():
            shutil.rmtree(runs)
        start = time.perf_counter()
        r = finetune_photos(folder, runs, models=args.models, holdout=count - args.shots,
                            epochs=epochs, seed=args.seed, progress=False)
    except TwinError as error:
        print(f"transfer.py: error: {error}", file=sys.stderr)
        return 2
    result = {"benchmark": "transfer", "source": "real", "folder": str(folder),
              "machine": machine_info(), "commit": commit(), "command": sys.argv,
              "photos": count, "shots": args.shots, "epochs": list(epochs), "seed": args.seed,
              **_figures(r), "seconds": {"finetune": round(time.perf_counter() - start, 1)}}
    out = Path(args.out) if args.out else RESULTS / f"transfer_{folder.name}.json"
    write_json_atomic(out, result)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
