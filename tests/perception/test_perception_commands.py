"""``twin localize`` and ``twin recognize`` (twin.perception.commands): options, defaults, reports
and one-line errors; ``twin recognize`` end to end on an image whose classifiers were fitted to
it, given as an image, as a data set's sample, as a chesscog export's sample and through
``cameras.json``.
"""

from __future__ import annotations

import json
import subprocess
import sys

import chess
import cv2
import numpy as np
import pytest

from twin import config
from twin.cli import build_parser, main
from twin.perception import commands


def _subparser(name: str):
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    return sub.choices[name]


# ------------------------------------------------------------------------------------------
# twin localize
# ------------------------------------------------------------------------------------------
def test_localize_defaults_and_help_come_from_the_config():
    p = _subparser("localize")
    args = p.parse_args([])
    assert args.captures == config.LOCALIZATION_CAPTURES
    text = p.format_help()
    assert f"default {config.CAMERA_WIDTH}" in text and f"default {config.CAMERA_HEIGHT}" in text
    assert f"default {config.LOCALIZATION_CAPTURES}" in text


def test_hand_eye_error_parses_mm_and_degrees():
    assert commands.parse_hand_eye_error("2,0.5") == (2.0, 0.5)
    for bad in ("2", "a,b", "1,-1", "inf,0"):
        with pytest.raises(Exception, match="MM"):
            commands.parse_hand_eye_error(bad)


def test_format_report_names_each_figure():
    report = {"square_error": {"mean_mm": 0.3, "max_mm": 0.4, "xy_mean_mm": 0.2,
                               "xy_max_mm": 0.25, "z_mm": 0.1},
              "pose_error": {"dx_mm": 0.1, "dy_mm": -0.1, "dz_mm": 0.2, "dyaw_deg": 0.001},
              "hand_eye_error": {"translation_mm": 1.0, "rotation_deg": 0.0},
              "markers_seen": [[1, 2, 3, 4], [1, 2, 4]], "image_size": [960, 540],
              "timings_s": {"build": 1.0, "render": 2.0, "localize": 0.1}, "captures": 2,
              "view": "hover", "exposure": 1.0, "corner_noise_px": 0.0, "fit_rms_mm": 0.36,
              "fitted_pose": {"x_mm": 1, "y_mm": 2, "yaw_deg": 0.1, "z_mm": 15},
              "true_pose": {"x_mm": 1, "y_mm": 2, "yaw_deg": 0.1, "z_mm": 15}}
    text = commands.format_report(report)
    assert "2 captures of the hover view (960x540" in text and "markers 1 2 3 4" in text
    assert "mean 0.30 mm  max 0.40 mm" in text and "hand-eye 1.00 mm" in text


@pytest.mark.slow
def test_cli_localize_json(capsys):
    rc = main(["localize", "--json", "--seed", "1", "--captures", "2",
               "--width", "960", "--height", "540", "--hand-eye-error", "1,0.1"])
    assert rc == 0
    report = json.loads(capsys.readouterr().out)
    for key in ("fen", "seed", "captures", "markers_seen", "fitted_pose", "true_pose",
                "pose_error", "square_error", "hand_eye_error", "timings_s", "fit_rms_mm"):
        assert key in report
    assert report["captures"] == 2 and report["image_size"] == [960, 540]
    assert set(report["square_error"]) >= {"mean_mm", "max_mm", "xy_mean_mm", "z_mm"}
    assert report["hand_eye_error"]["translation_mm"] == pytest.approx(1.0)
    assert report["hand_eye_error"]["rotation_deg"] == pytest.approx(0.1)
    assert report["square_error"]["max_mm"] < 6.0
    moved = report["true_pose"]
    assert abs(moved["x_mm"]) <= 30.0 and abs(moved["yaw_deg"]) <= 3.0
    assert (moved["x_mm"], moved["yaw_deg"]) != (0.0, 0.0)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--captures", "0"], "--captures"),
        (["--hand-eye-error", "2"], "--hand-eye-error"),
        (["--hand-eye-error", "1,-1"], "--hand-eye-error"),
        (["--noise", "nan"], "--noise"),
        (["--width", "640"], "--width and --height"),
        (["--fen", "not a fen"], "invalid FEN"),
    ],
)
def test_cli_bad_arguments_give_one_line(capsys, args, message):
    assert main(["localize", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("twin: error: ") and message in err
    assert len(err.strip().splitlines()) == 1


def test_cli_entry_point_exit_status():
    proc = subprocess.run([sys.executable, "-m", "twin.cli", "localize", "--captures", "x"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "twin: error:" in proc.stderr


# ------------------------------------------------------------------------------------------
# twin recognize: arguments (checked before anything heavy is read)
# ------------------------------------------------------------------------------------------
def test_models_help_says_what_the_folder_holds():
    text = " ".join(_subparser("recognize").format_help().split())
    for words in ("DIR/occupancy and DIR/piece", "model.pt and model.json", "DIR/TASK/best",
                  "twin train --task occupancy --out DIR/occupancy",
                  "twin train --task piece --out DIR/piece"):
        assert words in text


@pytest.mark.parametrize(
    "args, message",
    [
        ([], "give --image PNG or --dataset DIR --index I"),
        (["--image", "a.png", "--dataset", "d"], "give --image PNG or --dataset"),
        (["--dataset", "d"], "--dataset needs --index"),
        (["--dataset", "d", "--index", "0", "--camera", "c.json"], "leave out --camera"),
        (["--dataset", "d", "--index", "0", "--corners", "c.json"], "leave out --corners"),
        (["--image", "a.png", "--index", "0"], "--index belongs to --dataset"),
        (["--image", "a.png", "--photo-name", "x.png"], "--photo-name names an entry"),
        (["--image", "a.png", "--camera", "c.json", "--corners", "k.json"], "not both"),
        (["--dataset", "d", "--index", "-1"], "a sample index is >= 0"),
        (["--image", "a.png", "--camera", "c.json"], "models folder not found"),
    ],
)
def test_recognize_bad_arguments_give_one_line(capsys, tmp_path, args, message):
    assert main(["recognize", "--models", str(tmp_path / "none"), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("twin: error: ") and message in err
    assert len(err.strip().splitlines()) == 1


# ------------------------------------------------------------------------------------------
# twin recognize: end to end
# ------------------------------------------------------------------------------------------
def _recognize(capsys, *args) -> tuple[int, dict | str]:
    code = main(["recognize", *map(str, args)])
    captured = capsys.readouterr()
    if code != 0:
        assert len(captured.err.strip().splitlines()) == 1, captured.err
        return code, captured.err
    return code, json.loads(captured.out) if "--json" in args else captured.out


@pytest.mark.slow
def test_recognize_command_reads_the_image_its_models_were_fitted_to(tmp_path, capsys):
    """Classifiers fitted to one rendered image read it back exactly through the command: the
    recognizer cuts the very crops the data set's reader cut for training."""
    from twin.datagen.export import export_chesscog
    from twin.datagen.reader import SyntheticDataset
    from twin.datagen.run import generate
    from twin.datagen.settings import GenerationConfig
    from twin.perception.tasks import get_task
    from twin.train.data import ArrayChunks, sample_crops
    from twin.train.trainer import TrainConfig, Trainer

    folder = tmp_path / "ds"
    generate(folder, GenerationConfig(positions=1, seed=21, width=640, height=360, shard_size=1),
             workers=0, progress=False)
    with SyntheticDataset(folder) as ds:
        sample = ds[0]
        image = sample.image()
        models = tmp_path / "models"
        for task, hw, epochs in (("occupancy", (32, 32), 25), ("piece", (64, 32), 40)):
            arrays = sample_crops(sample, get_task(task), hw)
            cfg = TrainConfig(task=task, arch="small_cnn", epochs_all=epochs, lr_all=3e-3,
                              batch_size=16, augment=False, input_hw_fixed=list(hw))
            Trainer(cfg, models / task, ArrayChunks(arrays), arrays, progress=False).run()
        png = tmp_path / "image.png"
        cv2.imwrite(str(png), image[..., ::-1])
        camera = {"K": np.asarray(sample.K).tolist(),
                  "T_world_cam": np.asarray(sample.T_world_cam).tolist(),
                  "board_pose": [float(v) for v in sample.board_pose]}
        (tmp_path / "camera.json").write_text(json.dumps(camera))
        (tmp_path / "corners.json").write_text(json.dumps(np.asarray(sample.corners_px).tolist()))
        truth = chess.Board(sample.fen)

    assert main(["recognize", "--image", str(png), "--camera", str(tmp_path / "camera.json"),
                 "--models", str(models), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["placement"] == truth.board_fen()
    assert len(out["squares"]) == 64 and out["seconds"]["total"] > 0

    assert main(["recognize", "--image", str(png), "--corners", str(tmp_path / "corners.json"),
                 "--models", str(models), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["placement"] == truth.board_fen()

    (tmp_path / "k.json").write_text(json.dumps({"K": camera["K"]}))  # markers route
    code = main(["recognize", "--image", str(png), "--camera", str(tmp_path / "k.json"),
                 "--models", str(models), "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err  # the board fitted to the markers reads the same position
    assert json.loads(captured.out)["placement"] == truth.board_fen()

    assert main(["recognize", "--image", str(tmp_path / "none.png"), "--camera",
                 str(tmp_path / "camera.json"), "--models", str(models)]) == 2
    assert "cannot read the image" in capsys.readouterr().err
    assert main(["recognize", "--image", str(png), "--camera", str(tmp_path / "camera.json"),
                 "--models", str(tmp_path)]) == 2
    assert "checkpoint" in capsys.readouterr().err

    # Issue 16: a sample of the HDF5 data set, with its stored camera and board ...
    code, out = _recognize(capsys, "--dataset", folder, "--index", 0, "--models", models, "--json")
    assert code == 0 and out["placement"] == truth.board_fen()
    assert out["sample"] == {"where": f"{folder}[0] (shard_00000.h5)", "fen": truth.fen(),
                             "placement_matches": True}
    code, text = _recognize(capsys, "--dataset", folder, "--index", 0, "--models", models)
    assert code == 0 and f"stored    {truth.board_fen()}  (matches;" in text
    code, err = _recognize(capsys, "--dataset", folder, "--index", 1, "--models", models)
    assert code == 2 and "--index 1 is out of range" in err and "holds 1 samples" in err
    # ... and of its chesscog export; the export's label JSON also serves as --camera.
    export = tmp_path / "export"
    export_chesscog(folder, export)
    (label,) = export.glob("*/0.json")
    code, out = _recognize(capsys, "--dataset", export, "--index", 0, "--models", models, "--json")
    assert code == 0 and out["placement"] == truth.board_fen() and out["sample"]["where"] == str(label)
    code, out = _recognize(capsys, "--image", label.with_suffix(".png"), "--camera", label,
                           "--models", models, "--json")
    assert code == 0 and out["placement"] == truth.board_fen()

    # A cameras.json entry, by FILE#NAME, by --photo-name, or by the image's own name.
    cameras = tmp_path / "cameras.json"
    cameras.write_text(json.dumps({"other.png": {"K": camera["K"]}, "image.png": camera}))
    for args in (["--camera", f"{cameras}#image.png"],
                 ["--camera", cameras, "--photo-name", "image.png"],
                 ["--camera", cameras]):
        code, out = _recognize(capsys, "--image", png, *args, "--models", models, "--json")
        assert code == 0 and out["placement"] == truth.board_fen(), args
    code, err = _recognize(capsys, "--image", png, "--camera", f"{cameras}#nope.png",
                           "--models", models)
    assert code == 2 and "has no camera for 'nope.png'" in err and "image.png" in err

    # Corners far outside the image, or a board pose that puts it outside: one clear line.
    (tmp_path / "far.json").write_text(json.dumps([[-5000, 9000], [8000, 9000], [8000, -4000],
                                                   [-5000, -4000]]))
    code, err = _recognize(capsys, "--image", png, "--corners", tmp_path / "far.json",
                           "--models", models)
    assert code == 2 and "--corners:" in err and "lie outside the 640x360 image" in err
    aside = dict(camera, board_pose=[camera["board_pose"][0] + 1.0, *camera["board_pose"][1:]])
    (tmp_path / "aside.json").write_text(json.dumps(aside))
    code, err = _recognize(capsys, "--image", png, "--camera", tmp_path / "aside.json",
                           "--models", models)
    assert code == 2 and "the camera file's board pose:" in err and "outside the 640x360" in err
