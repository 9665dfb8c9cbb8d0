"""Benchmark: few-shot adaptation (``twin finetune --photos``) to photos of another domain.

No real photo set can be downloaded here, so the "photos" are the twin's renders of a domain
its training set does not use (:data:`CLUB_SET`): a green vinyl club board (the board's
material tinted green; the training tints are warm) with glossy pieces (specular and shininess
beyond the training ranges), pushed towards what a phone makes of it (:func:`phone_processing`:
a warm white balance, a gamma, a blur and a downscale, strong JPEG compression). Positions of Fischer's games (``--seed``, not the training set's 7) are
rendered from the ready view, processed, saved with chesscog-style labels (fen, the corners
unordered), and ``twin finetune --photos`` fine-tunes the shipped classifiers on some of them,
holding ``--holdout`` out, which it reads before and after. Prints the figures and writes
``benchmarks/results/photo_adaptation.json``.

Run: ``python benchmarks/photo_adaptation.py --photos 12 --holdout 4`` (a few minutes).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import twin  # noqa: F401  (sets MUJOCO_GL)

DEFAULT_OUT = Path(__file__).resolve().parent / "results" / "photo_adaptation.json"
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
    p.add_argument("--photos", type=int, default=12)
    p.add_argument("--holdout", type=int, default=4)
    p.add_argument("--epochs", default="2+4", help="HEAD+ALL (2+4)")
    p.add_argument("--seed", type=int, default=99)
    p.add_argument("--size", default="1920x1080")
    p.add_argument("--pgn", default=str(PGN))
    p.add_argument("--work", default="/tmp/photo_adaptation", help="photos and runs (scratch)")
    p.add_argument("--out", default=str(DEFAULT_OUT))
    args = p.parse_args(argv)
    if not Path(args.pgn).is_file():
        print(f"photo_adaptation.py: error: no PGN file {args.pgn}", file=sys.stderr)
        return 2
    if not 1 <= args.holdout < args.photos:
        print("photo_adaptation.py: error: --holdout must be at least 1 and below --photos",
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
    r = finetune_photos(photos, runs, holdout=args.holdout, epochs=epochs, seed=args.seed,
                        progress=False)
    result = {"benchmark": "photo_adaptation", "machine": machine_info(), "commit": commit(),
              "command": sys.argv,
              "materials": CLUB_SET, "processing": PROCESSING, "photos": args.photos, "holdout": args.holdout,
              "size": list(size), "epochs": list(epochs), "seed": args.seed,
              "train": r["train"], "held_out": r["held_out"], "sizes": r["sizes"],
              "before": r["before"], "after": r["after"],
              "seconds": {"photos": round(rendered, 1),
                          "finetune": round(time.perf_counter() - start - rendered, 1)}}
    for when in ("before", "after"):
        read = r[when]["read"]
        print(f"{when:6s}: squares {read['valid']['squares']:.2%}, boards "
              f"{read['valid']['boards']:.0%} (valid); {read['argmax']['squares']:.2%}, "
              f"{read['argmax']['boards']:.0%} (argmax); occupancy crops "
              f"{r[when]['occupancy']['accuracy']:.2%}, piece crops {r[when]['piece']['accuracy']:.2%}")
    write_json_atomic(Path(args.out), result)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
