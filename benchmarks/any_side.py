"""Benchmark: recognition from any side of the board (issue 14), with the shipped classifiers.

Positions of the data set's kind (Fischer's games; any placement) are rendered from the robot's
``ready`` camera on White's side and from the same camera turned about the board's centre by
90, 180 and 270 degrees (the h-file's side, Black's side, the a-file's side), at the ZED2's
1920 x 1080. Each image is read through its true board geometry, with the crops cut as seen from
the camera's side (``any_side``, the default, :mod:`twin.perception.board_side`) and as chesscog
cuts them, from White's side whatever the camera (``white_only``). Prints the table and writes
``benchmarks/results/any_side.json``.

Run: ``python benchmarks/any_side.py --positions 20`` (about 1 s a render and a reading here).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import twin  # noqa: F401  (sets MUJOCO_GL)

DEFAULT_OUT = Path(__file__).resolve().parent / "results" / "any_side.json"
#: Turn of the camera about the board's vertical axis (deg) -> the side it then stands on.
TURNS = {0: "white", 90: "h-file", 180: "black", 270: "a-file"}


def _turned_cameras(scene) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(name, position, rotation matrix) of the ready camera turned about the board's centre."""
    cam = scene.data.cam("ready")
    pose = scene.config.board_pose
    centre = np.array([pose.x, pose.y, 0.0])
    out = []
    for deg in TURNS:
        if deg == 0:
            continue
        a = math.radians(deg)
        Rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
        out.append((f"turned_{deg}", centre + Rz @ (cam.xpos - centre), Rz @ cam.xmat.reshape(3, 3)))
    return out


def _scene(fen: str, seed: int):
    import mujoco

    from twin.scenes.builder import build_scene

    probe = build_scene(fen=fen, seed=seed)
    cameras = _turned_cameras(probe)
    fovy = float(probe.model.cam_fovy[probe.model.camera("ready").id])

    def extend(spec):
        for name, pos, R in cameras:
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, R.ravel())
            spec.worldbody.add_camera(name=name, pos=pos, quat=quat, fovy=fovy)

    return build_scene(fen=fen, seed=seed, extend=extend)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--positions", type=int, default=20)
    p.add_argument("--seed", type=int, default=99,
                   help="positions and piece jitter (default 99: not the training set's 7)")
    p.add_argument("--pgn", default=str(Path(__file__).resolve().parents[2] / "shared" / "data"
                                        / "fischer.pgn"))
    p.add_argument("--models", default=None, help="default: the shipped classifiers")
    p.add_argument("--size", default="1920x1080")
    p.add_argument("--out", default=str(DEFAULT_OUT))
    args = p.parse_args(argv)
    if args.positions < 1:
        print("any_side.py: error: --positions must be at least 1", file=sys.stderr)
        return 2
    if not Path(args.pgn).is_file():
        print(f"any_side.py: error: no PGN file {args.pgn}", file=sys.stderr)
        return 2
    import chess
    import copy

    from twin.datagen.positions import dataset_positions
    from twin.files import write_json_atomic
    from twin.machine import machine_info
    from twin.perception.projection import project_board
    from twin.perception.recognize import Recognizer
    from twin.perception.shipped import resolve_models
    from twin.scenes.render import SceneRenderer, extrinsics, intrinsics

    width, height = (int(v) for v in args.size.split("x"))
    models = resolve_models(args.models)
    any_side = Recognizer(models, device="cpu", decode="valid")
    white_only = copy.copy(any_side)
    white_only.any_side = False
    readers = {"any_side": any_side, "white_only": white_only}
    fens = [p.fen for p in dataset_positions(args.positions, args.seed, args.pgn)]
    tally = {side: {name: {"squares": 0, "wrong": 0, "boards": 0, "clean": 0} for name in readers}
             for side in TURNS.values()}
    start = time.perf_counter()
    for i, fen in enumerate(fens):
        scene = _scene(fen, args.seed + i)
        truth = chess.Board(fen)
        renderer = SceneRenderer(scene)
        try:
            for deg, side in TURNS.items():
                view = "ready" if deg == 0 else f"turned_{deg}"
                image = renderer.render(view, width, height)
                K = intrinsics(scene, view, width, height).matrix()
                geometry = project_board(scene.config.board_pose, K, extrinsics(scene, view))
                for name, reader in readers.items():
                    got = reader.read(image, geometry).recognition.board()
                    wrong = sum(truth.piece_at(sq) != got.piece_at(sq) for sq in chess.SQUARES)
                    t = tally[side][name]
                    t["squares"] += 64
                    t["wrong"] += wrong
                    t["boards"] += 1
                    t["clean"] += wrong == 0
        finally:
            renderer.close()
        print(f"  {i + 1}/{len(fens)} positions", flush=True)
    figures = {side: {name: {"per_square_accuracy": 1 - t["wrong"] / t["squares"],
                             "boards_without_error": t["clean"] / t["boards"], **t}
                      for name, t in by.items()} for side, by in tally.items()}
    print(f"\n{'camera side':12s} {'any_side: squares / boards':>30s} {'white_only: squares / boards':>32s}")
    for side, by in figures.items():
        a, w = by["any_side"], by["white_only"]
        print(f"{side:12s} {a['per_square_accuracy']:>18.2%} / {a['boards_without_error']:>7.1%}"
              f" {w['per_square_accuracy']:>20.2%} / {w['boards_without_error']:>7.1%}")
    result = {"benchmark": "any_side", "machine": machine_info(), "command": sys.argv,
              "models": str(models), "positions": len(fens), "seed": args.seed,
              "size": [width, height], "decoder": "valid", "figures": figures,
              "seconds": round(time.perf_counter() - start, 1),
              "note": "ready camera turned about the board's centre; true board geometry"}
    write_json_atomic(Path(args.out), result)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
