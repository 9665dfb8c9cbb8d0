"""``twin localize`` and ``twin recognize``.

``twin recognize``: read the position in an image (or in a stored sample of a data set) with the
trained classifiers and check it (:mod:`twin.perception.recognize`).

``twin localize``: locate the board like the robot does and measure the error against the truth.

Builds a scene with the board moved and turned at random (by the seed) from its default
placement, puts the arm in the hover pose, takes K captures of the hover view, localizes the board
from its ArUco markers and reports the fitted pose and the per-square position error against the
board pose in the simulator. MuJoCo and the scene are imported inside the command.
"""

from __future__ import annotations

import argparse
import json
import math

from twin import config
from twin.arguments import add_panda_argument, non_negative_float, positive_int
from twin.errors import TwinError
from twin.perception.decode import DECODERS


def parse_hand_eye_error(text: str) -> tuple[float, float]:
    """Parse ``MM,DEG`` (translation in mm, rotation in degrees, both >= 0).

    Raises:
        argparse.ArgumentTypeError: For anything else (the command line prints it on one line).
    """
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"expected MM,DEG (e.g. 2,0.5), got {text!r}")
    try:
        mm, deg = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected MM,DEG (e.g. 2,0.5), got {text!r}") from None
    if not (math.isfinite(mm) and math.isfinite(deg)) or mm < 0 or deg < 0:
        raise argparse.ArgumentTypeError(f"MM and DEG must be finite and >= 0, got {text!r}")
    return mm, deg


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``localize`` and ``recognize`` subcommands."""
    _register_recognize(subparsers)
    p = subparsers.add_parser(
        "localize",
        help="localize the board from the hover view's ArUco markers; error against the truth",
        description="Build a scene with the board placed at random (by --seed) near its default "
        "placement, take K captures of the hover view, fit the board to its ArUco markers and "
        "report the fitted pose and the per-square error against the simulator.",
    )
    p.add_argument("--fen", default="startpos", help="a FEN, or 'startpos'")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the board placement, the pieces' jitter and the noise (default 0)")
    p.add_argument("--captures", type=positive_int, default=config.LOCALIZATION_CAPTURES,
                   metavar="K",
                   help=f"captures to average (default {config.LOCALIZATION_CAPTURES}, as the robot)")
    p.add_argument("--noise", type=non_negative_float, default=0.0, metavar="SIGMA_PX",
                   help="extra Gaussian noise on the detected marker corners, pixels (default 0)")
    p.add_argument("--hand-eye-error", type=parse_hand_eye_error, default=(0.0, 0.0),
                   metavar="MM,DEG",
                   help="hand-eye calibration error: translation (mm) and rotation (deg), in "
                   "random directions drawn from the seed (default 0,0)")
    p.add_argument("--sensor-noise", type=non_negative_float, default=None, metavar="LEVELS",
                   help="Gaussian sensor noise of each capture, 8-bit gray levels (default 2)")
    p.add_argument("--width", type=positive_int, default=None,
                   help=f"capture width in pixels (default {config.CAMERA_WIDTH}, the ZED2's "
                   f"HD1080)")
    p.add_argument("--height", type=positive_int, default=None,
                   help=f"capture height in pixels (default {config.CAMERA_HEIGHT})")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_panda_argument(p)
    p.set_defaults(func=_cmd_localize)


def _cmd_localize(args: argparse.Namespace) -> int:
    import time

    from twin.perception.hand_eye import HandEyeError
    from twin.perception.localization_scene import (CameraSettings, build_localization_scene,
                                                    randomized_board_pose, seed_streams)
    from twin.perception.pipeline import localize_in_scene
    from twin.scenes.placement import parse_fen
    from twin.scenes.render import check_image_size

    parse_fen(args.fen)  # fail on a bad FEN before the expensive work
    if (args.width is None) != (args.height is None):
        raise TwinError("give both --width and --height, or neither")
    defaults = CameraSettings()
    width = args.width if args.width is not None else defaults.width
    height = args.height if args.height is not None else defaults.height
    if width < 64 or height < 64:
        raise TwinError(f"capture size {width}x{height} is too small (at least 64x64)")
    check_image_size(width, height)
    camera = CameraSettings(
        width=width,
        height=height,
        sensor_noise=defaults.sensor_noise if args.sensor_noise is None else args.sensor_noise,
    )
    place_rng, noise_rng, hand_eye_rng = seed_streams(args.seed)
    board_pose = randomized_board_pose(place_rng)
    mm, deg = args.hand_eye_error
    hand_eye = HandEyeError.random(mm, deg, hand_eye_rng)

    t0 = time.perf_counter()
    scene = build_localization_scene(
        args.fen, board_pose=board_pose, seed=args.seed, camera=camera, panda_path=args.panda
    )
    t1 = time.perf_counter()
    result = localize_in_scene(
        scene,
        captures=args.captures,
        camera=camera,
        hand_eye=hand_eye,
        corner_noise_px=args.noise,
        rng=noise_rng,
    )
    report = {
        "fen": scene.board.fen(),
        "seed": args.seed,
        **result.to_dict(),
    }
    report["timings_s"] = {"build": t1 - t0, **report["timings_s"]}
    if args.json:
        print(json.dumps(report, indent=2))
    else:
        print(format_report(report))
    return 0


def format_report(report: dict) -> str:
    """Return the human-readable form of a ``twin localize`` report."""

    def pose_line(name: str, pose: dict) -> str:
        return (f"{name:13s} x {pose['x_mm']:+8.2f} mm  y {pose['y_mm']:8.2f} mm  "
                f"yaw {pose['yaw_deg']:+7.3f} deg  z {pose['z_mm']:6.2f} mm")

    err = report["square_error"]
    pe = report["pose_error"]
    he = report["hand_eye_error"]
    seen = sorted({m for ids in report["markers_seen"] for m in ids})
    w, h = report["image_size"]
    t = report["timings_s"]
    lines = [
        f"board localized from {report['captures']} captures of the {report['view']} view "
        f"({w}x{h}, exposure {report['exposure']:.2f}); markers {' '.join(map(str, seen))}",
        pose_line("fitted pose", report["fitted_pose"]) + f"  (fit rms {report['fit_rms_mm']:.2f} mm)",
        pose_line("true pose", report["true_pose"]),
        f"{'pose error':13s} dx {pe['dx_mm']:+.2f} mm  dy {pe['dy_mm']:+.2f} mm  "
        f"dz {pe['dz_mm']:+.2f} mm  dyaw {pe['dyaw_deg']:+.3f} deg",
        f"{'square error':13s} mean {err['mean_mm']:.2f} mm  max {err['max_mm']:.2f} mm  "
        f"(xy mean {err['xy_mean_mm']:.2f}, max {err['xy_max_mm']:.2f} mm; z {err['z_mm']:+.2f} mm)",
    ]
    if he["translation_mm"] > 0 or he["rotation_deg"] > 0 or report["corner_noise_px"] > 0:
        lines.append(f"{'injected':13s} hand-eye {he['translation_mm']:.2f} mm, "
                     f"{he['rotation_deg']:.3f} deg; corner noise {report['corner_noise_px']:.2f} px")
    lines.append(f"{'time':13s} build {t['build']:.1f} s  render {t['render']:.1f} s  "
                 f"localize {t['localize']:.2f} s")
    return "\n".join(lines)


# ------------------------------------------------------------------------------------------
# twin recognize
# ------------------------------------------------------------------------------------------
#: What ``--models`` holds, for ``twin recognize --help``.
MODELS_HELP = (
    "folder with one checkpoint per classifier: DIR/occupancy and DIR/piece, each a checkpoint "
    "folder (model.pt and model.json) or a twin train run, whose best epoch DIR/TASK/best is "
    "used. Train into it with twin train --task occupancy --out DIR/occupancy and twin train "
    "--task piece --out DIR/piece")


def _index(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a sample index (0, 1, ...), got {text!r}") \
            from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"a sample index is >= 0, got {value}")
    return value


def _register_recognize(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "recognize",
        help="read the position in an image with the trained classifiers; check it",
        description="Crop every square of an image (board geometry from the camera file's board "
        "pose, from the ArUco markers seen through that camera, or from labelled --corners), "
        "classify occupancy and pieces in one batch each, print the FEN with per-square "
        "probabilities, and run the two-step legality check: a valid position (else 'retry'), "
        "and with --previous-fen the legal move that explains the change (else 'halt'). "
        "The image is --image, or sample --index of a --dataset (a twin datagen folder or a "
        "chesscog export), whose stored camera and board give the geometry. Every square's "
        "centre must lie inside the image.",
    )
    p.add_argument("--image", metavar="PNG", default=None, help="the camera image")
    p.add_argument("--dataset", metavar="DIR", default=None,
                   help="read the image, camera and board of a stored sample instead: a twin "
                   "datagen folder (HDF5 shards) or a twin datagen export --format chesscog "
                   "folder; with --index")
    p.add_argument("--index", type=_index, default=None, metavar="I",
                   help="the sample of --dataset (its index in the data set)")
    p.add_argument("--camera", metavar="JSON", default=None,
                   help="camera file: K and T_world_cam, optionally board_pose (twin render "
                   "--camera-out), a chesscog export's label JSON, or a cameras.json of photo "
                   "names (one entry: FILE#NAME, --photo-name NAME, or the --image's file name)")
    p.add_argument("--photo-name", metavar="NAME", default=None,
                   help="the entry of a cameras.json given as --camera")
    p.add_argument("--corners", metavar="JSON", default=None,
                   help="labelled playing-area corners a1, h1, h8, a8 in pixels (a JSON list of "
                   "four [x, y]), instead of localizing the board")
    p.add_argument("--models", default=None, metavar="DIR",
                   help=MODELS_HELP + " (default: the classifiers shipped with the package; "
                   "twin models info shows their card)")
    p.add_argument("--previous-fen", default=None, metavar="FEN",
                   help="the last known position: find the move that explains the change")
    p.add_argument("--turn", choices=("w", "b"), default=None,
                   help="side to move without --previous-fen (default w)")
    p.add_argument("--device", choices=("auto", "cpu", "cuda"), default="auto")
    p.add_argument("--decode", choices=DECODERS, default="argmax",
                   help="argmax: each square on its own (chesscog); valid: the most probable "
                        "placement with one king a side and reachable material")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_cmd_recognize)


def _read_json_file(path: str, what: str):
    from pathlib import Path

    try:
        return json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise TwinError(f"{what} file not found: {path}") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise TwinError(f"{what} file {path} is not readable JSON: {exc}") from None


def _check_recognize_arguments(args: argparse.Namespace) -> None:
    """Refuse contradictory or missing inputs before anything heavy is imported."""
    if (args.image is None) == (args.dataset is None):
        raise TwinError("recognize: give --image PNG or --dataset DIR --index I")
    if args.dataset is not None:
        if args.index is None:
            raise TwinError("recognize: --dataset needs --index I (the sample to read)")
        given = [f"--{name}" for name in ("camera", "photo_name", "corners")
                 if getattr(args, name) is not None]
        if given:
            raise TwinError(f"recognize: --dataset brings its own camera and board; leave out "
                            f"{', '.join(o.replace('_', '-') for o in given)}")
    elif args.index is not None:
        raise TwinError("recognize: --index belongs to --dataset")
    if args.photo_name is not None and args.camera is None:
        raise TwinError("recognize: --photo-name names an entry of the cameras.json of --camera")
    if args.camera is not None and args.corners is not None:
        raise TwinError("recognize: give --camera or --corners, not both")


def image_geometry(image, camera: dict | None, corners=None):
    """Return the board geometry of an image: labelled corners, a known board pose, or markers.

    Every square's centre must lie inside the image, whatever the source of the geometry.

    Args:
        image: (H, W, 3) uint8 RGB.
        camera: A camera record: ``K``, and when the board pose is known ``T_world_cam`` and
            ``board_pose`` (``[x, y, yaw, z]`` or a dict); else the board is fitted to the
            markers the image shows. None when ``corners`` are given.
        corners: (4, 2) pixel corners a1, h1, h8, a8, or None.

    Raises:
        TwinError: Neither usable corners nor a camera; a camera file without K;
            too few markers found (a subclass naming the missing ids); a board behind the
            camera or with squares outside the image (:class:`twin.errors.BoardNotInViewError`).
    """
    import numpy as np

    from twin.perception.projection import (geometry_from_corners, project_board,
                                            require_squares_in_image)

    height, width = image.shape[:2]
    if corners is not None:
        try:
            geometry = geometry_from_corners(np.asarray(corners, dtype=float))
        except (TypeError, ValueError) as exc:
            raise TwinError(f"corners: {exc}") from None
        return require_squares_in_image(geometry, width, height, "--corners")
    if camera is None:
        raise TwinError("give --camera (K, with T_world_cam and board_pose if known) or --corners")
    from twin.perception.camera_record import board_pose, camera_matrices
    from twin.perception.marker_fit import geometry_from_markers

    pose = camera.get("board_pose") if isinstance(camera, dict) else None
    K, T, _ = camera_matrices(camera, "the camera file", need_T=pose is not None)
    if pose is not None:
        geometry = project_board(board_pose(pose, "the camera file"), K, T)
        return require_squares_in_image(geometry, width, height,
                                        "the camera file's board pose")
    # No board pose: fit the board to the markers this image shows (at least three), through
    # the camera's intrinsics; the same fit reads a user's own photos (twin.perception.photo_set).
    from twin.perception.markers import detect_markers

    geometry = geometry_from_markers(detect_markers(image), K, width)
    return require_squares_in_image(geometry, width, height, "the board fitted to the markers")


def _cmd_recognize(args: argparse.Namespace) -> int:
    _check_recognize_arguments(args)
    from pathlib import Path

    from twin.perception.shipped import resolve_models

    if args.models is not None and not Path(args.models).is_dir():
        raise TwinError(f"models folder not found: {args.models} ({MODELS_HELP})")
    args.models = resolve_models(args.models)
    previous = None
    if args.previous_fen is not None:
        from twin.scenes.placement import parse_fen

        previous = parse_fen(args.previous_fen)

    import chess

    from twin.perception.recognize import Recognizer, find_checkpoint

    for task in ("occupancy", "piece"):
        find_checkpoint(args.models, task)  # a missing checkpoint is named before any work
    sample = None
    if args.dataset is not None:
        from twin.perception.dataset_sample import read_dataset_sample

        sample = read_dataset_sample(args.dataset, args.index)
        image, camera, corners = sample.image, sample.camera, None
    else:
        import cv2

        from twin.perception.camera_record import read_camera_file

        camera = (read_camera_file(args.camera, args.photo_name, Path(args.image).name)
                  if args.camera else None)
        corners = _read_json_file(args.corners, "corners") if args.corners else None
        if not Path(args.image).is_file():  # before OpenCV, which warns on stderr
            raise TwinError(f"cannot read the image {args.image}: no such file")
        image = cv2.imread(args.image, cv2.IMREAD_COLOR)
        if image is None:
            raise TwinError(f"cannot read the image {args.image}")
        image = image[..., ::-1].copy()
    geometry = image_geometry(image, camera, corners)
    recognizer = Recognizer(args.models, device=args.device, decode=args.decode)
    turn = None if args.turn is None else args.turn == "w"
    reading = recognizer.read(image, geometry, previous=previous, turn=turn)
    out = reading.to_dict()
    if sample is not None:
        truth = sample.fen.split()[0]
        out["sample"] = {"where": sample.where, "fen": sample.fen,
                         "placement_matches": out["placement"] == truth}
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    lines = [f"placement {out['placement']}  ({out['outcome']})"]
    if out.get("fen"):
        lines.append(f"fen       {out['fen']}")
    for reason in out.get("retry_reasons", []):
        lines.append(f"retry:    {reason}")
    if out.get("move"):
        lines.append(f"move      {out['move']['san']} ({out['move']['uci']})")
    if "halt" in out:
        lines.append(f"halt:     {out['halt']['reason']}")
    least = ", ".join(f"{s} {reading.recognition.square_probabilities[chess.parse_square(s)]:.3f}"
                      for s in out["least_certain"])
    lines.append(f"least certain squares: {least}")
    if sample is not None:
        verdict = "matches" if out["sample"]["placement_matches"] else "differs"
        lines.append(f"stored    {sample.fen.split()[0]}  ({verdict}; {sample.where})")
    lines.append(f"time      {out['seconds']['total']:.3f} s")
    print("\n".join(lines))
    return 0
