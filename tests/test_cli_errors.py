"""Bad input, every subcommand: one ``twin: error:`` line, exit status 2, nothing written lost.

Each row runs the command line in this process on a folder that already holds files (a PNG, a
JSON, a text file and a folder with a file in it), then checks the exit status, that stderr is
exactly one line naming the problem (the row's keyword), and that every file that was there is
unchanged and nothing new was left behind.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from twin.cli import EXIT_ERROR, main

#: Two white kings: a placement no game reaches.
TWO_KINGS = "4k3/8/8/8/8/8/8/K3K3 w - - 0 1"
#: Black to move while White stands in check: no game reaches it either.
WRONG_SIDE_IN_CHECK = "4k3/8/8/8/8/8/4r3/4K3 b - - 0 1"

# (id, argv with {d} for the folder, keyword the message must contain (case-insensitive))
ROWS = [
    # the command line itself
    ("unknown-command", ["fly"], "invalid choice"),
    ("no-command", [], "required"),
    # render
    ("render-unknown-view", ["render", "--view", "nowhere", "--out", "{d}/old.png"], "view"),
    ("render-zero-width", ["render", "--width", "0", "--out", "{d}/new.png"], "size"),
    ("render-negative-height", ["render", "--height", "-3", "--out", "{d}/new.png"], "size"),
    ("render-too-wide", ["render", "--width", "100000", "--out", "{d}/new.png"], "100000"),
    ("render-width-not-a-number", ["render", "--width", "wide", "--out", "{d}/new.png"], "width"),
    ("render-bad-fen", ["render", "--fen", "not a fen", "--out", "{d}/new.png"], "fen"),
    ("render-out-is-a-folder", ["render", "--out", "{d}/folder"], "directory"),
    ("render-out-unwritable", ["render", "--out", "/proc/twin_test/new.png"], "cannot write"),
    ("render-no-out", ["render"], "--out"),
    ("render-out-name-too-long", ["render", "--out", "{d}/" + "x" * 300 + ".png"], "too long"),
    ("render-out-under-sys", ["render", "--out", "/sys/twin_test.png"], "cannot write"),
    ("render-camera-out-folder",
     ["render", "--out", "{d}/new.png", "--camera-out", "{d}/folder"], "directory"),
    # scene
    ("scene-bad-fen", ["scene", "--fen", "8/8/8/x", "--out", "{d}/scene"], "fen"),
    ("scene-out-is-a-file", ["scene", "--out", "{d}/notes.txt"], "notes.txt"),
    # assets
    ("assets-no-verb", ["assets"], "required"),
    ("assets-unknown-option", ["assets", "info", "--yaml"], "--yaml"),
    # localize
    ("localize-zero-captures", ["localize", "--captures", "0"], "captures"),
    ("localize-captures-word", ["localize", "--captures", "five"], "captures"),
    ("localize-negative-noise", ["localize", "--noise", "-1"], "noise"),
    ("localize-hand-eye-one-number", ["localize", "--hand-eye-error", "2"], "MM,DEG"),
    ("localize-hand-eye-words", ["localize", "--hand-eye-error", "a,b"], "MM,DEG"),
    ("localize-bad-fen", ["localize", "--fen", "rnbqkbnr/pppppppp/9/8/8/8/PPPPPPPP/RNBQKBNR w"], "fen"),
    ("localize-zero-width", ["localize", "--width", "0"], "width"),
    ("localize-too-wide", ["localize", "--width", "100000", "--height", "100"], "100000"),
    # recognize
    ("recognize-no-image", ["recognize", "--camera", "{d}/cam.json", "--models", "{d}/models"],
     "--image"),
    ("recognize-missing-image",
     ["recognize", "--image", "{d}/missing.png", "--camera", "{d}/cam.json", "--models",
      "{d}/models"], "missing.png"),
    ("recognize-image-is-text",
     ["recognize", "--image", "{d}/notes.txt", "--camera", "{d}/cam.json", "--models",
      "{d}/models"], "notes.txt"),
    ("recognize-missing-camera",
     ["recognize", "--image", "{d}/old.png", "--camera", "{d}/nocam.json", "--models",
      "{d}/models"], "nocam.json"),
    ("recognize-camera-not-json",
     ["recognize", "--image", "{d}/old.png", "--camera", "{d}/notes.txt", "--models",
      "{d}/models"], "notes.txt"),
    ("recognize-unknown-decoder",
     ["recognize", "--image", "{d}/old.png", "--camera", "{d}/cam.json", "--models",
      "{d}/models", "--decode", "best"], "--decode"),
    ("recognize-bad-previous-fen",
     ["recognize", "--image", "{d}/old.png", "--camera", "{d}/cam.json", "--models",
      "{d}/models", "--previous-fen", "x"], "fen"),
    ("recognize-missing-models",
     ["recognize", "--image", "{d}/old.png", "--camera", "{d}/cam.json", "--models",
      "{d}/nomodels"], "nomodels"),
    ("recognize-dataset-missing",
     ["recognize", "--dataset", "{d}/noset", "--index", "0", "--models", "{d}/models"], "noset"),
    ("recognize-camera-entry-missing",
     ["recognize", "--image", "{d}/old.png", "--camera", "{d}/cam.json#img_C9.png", "--models",
      "{d}/models"], "img_C9.png"),
    # move
    ("move-no-move", ["move"], "--move"),
    ("move-illegal", ["move", "--move", "e2e5"], "e2e5"),
    ("move-not-uci", ["move", "--move", "pawn"], "pawn"),
    ("move-speed-zero", ["move", "--move", "e2e4", "--speed", "0"], "speed"),
    ("move-speed-too-fast", ["move", "--move", "e2e4", "--speed", "2"], "speed"),
    ("move-speed-word", ["move", "--move", "e2e4", "--speed", "fast"], "speed"),
    ("move-two-white-kings", ["move", "--fen", TWO_KINGS, "--move", "a1a2"], "king"),
    ("move-side-not-to-move-in-check",
     ["move", "--fen", WRONG_SIDE_IN_CHECK, "--move", "e8d8"], "check"),
    ("move-bad-fen", ["move", "--fen", "nonsense", "--move", "e2e4"], "fen"),
    ("move-video-unwritable",
     ["move", "--move", "e2e4", "--video", "/proc/twin_test/clip.mp4"], "cannot write"),
    ("move-video-folder", ["move", "--move", "e2e4", "--video", "{d}/folder"], "directory"),
    ("move-unknown-belief", ["move", "--move", "e2e4", "--belief", "psychic"], "belief"),
    ("move-bad-error-model", ["move", "--move", "e2e4", "--error-model", "{d}/none.json"],
     "none.json"),
    ("move-bad-compensation", ["move", "--move", "e2e4", "--compensation", "5"], "compensation"),
    # grasp-bench
    ("grasp-bench-unknown-square", ["grasp-bench", "--squares", "a1,z9", "--out", "{d}/gb"], "z9"),
    ("grasp-bench-unknown-piece", ["grasp-bench", "--pieces", "pawn,duck", "--out", "{d}/gb"],
     "duck"),
    ("grasp-bench-off-the-board",
     ["grasp-bench", "--shifts", "60", "--squares", "a1", "--out", "{d}/gb"], "off the board"),
    ("grasp-bench-zero-trials", ["grasp-bench", "--trials", "0", "--out", "{d}/gb"], "trials"),
    ("grasp-bench-bad-shift", ["grasp-bench", "--shifts", "edge,far", "--out", "{d}/gb"], "far"),
    ("grasp-bench-unknown-direction",
     ["grasp-bench", "--directions", "left,north", "--out", "{d}/gb"], "north"),
    ("grasp-bench-no-out", ["grasp-bench"], "--out"),
    ("grasp-bench-check-without-look",
     ["grasp-bench", "--no-hand-eye-check", "--out", "{d}/gb"], "--recentre"),
    ("grasp-bench-out-is-a-file", ["grasp-bench", "--out", "{d}/notes.txt"], "notes.txt"),
    ("grasp-bench-unknown-source",
     ["grasp-bench", "--error-model", "without:luck", "--out", "{d}/gb"], "luck"),
    # gesture
    ("gesture-unknown", ["gesture", "wave"], "wave"),
    ("gesture-speed-negative", ["gesture", "nod", "--speed", "-1"], "speed"),
    # datagen
    ("datagen-zero-positions", ["datagen", "--positions", "0", "--out", "{d}/set"], "positions"),
    ("datagen-unknown-domain",
     ["datagen", "--positions", "2", "--domain", "desert", "--out", "{d}/set"], "desert"),
    ("datagen-negative-width",
     ["datagen", "--positions", "2", "--width", "-5", "--out", "{d}/set"], "width"),
    ("datagen-too-wide",
     ["datagen", "--positions", "2", "--width", "100000", "--out", "{d}/set"], "100000"),
    ("datagen-piece-square-too-wide",
     ["datagen", "piece-square", "--width", "100000", "--out", "{d}/ps"], "100000"),
    ("datagen-missing-pgn",
     ["datagen", "--pgn", "{d}/none.pgn", "--positions", "2", "--out", "{d}/set"], "none.pgn"),
    ("datagen-resume-nothing", ["datagen", "--out", "{d}/noset", "--resume"], "resume"),
    ("datagen-resume-non-set", ["datagen", "--out", "{d}/folder", "--resume"], "folder"),
    ("datagen-inspect-missing", ["datagen", "inspect", "{d}/noset"], "noset"),
    ("datagen-preview-missing",
     ["datagen", "preview", "{d}/noset", "--index", "0", "--out", "{d}/p.png"], "noset"),
    ("datagen-export-missing", ["datagen", "export", "{d}/noset", "--out", "{d}/x"], "noset"),
    ("datagen-piece-square-negative-seed",
     ["datagen", "piece-square", "--out", "{d}/ps", "--seed", "-1"], "seed"),
    ("datagen-game-missing-pgn",
     ["datagen", "game", "--pgn", "{d}/none.pgn", "--games", "1", "--out", "{d}/g"], "none.pgn"),
    ("datagen-game-bad-games",
     ["datagen", "game", "--pgn", "{d}/notes.txt", "--games", "first", "--out", "{d}/g"], "games"),
    ("datagen-shard-past-the-last-part",
     ["datagen", "--positions", "2", "--shard", "2/2", "--out", "{d}/set"], "part 2 of 2"),
    ("datagen-ray-not-an-address",
     ["datagen", "--positions", "2", "--out", "{d}/set", "--ray", "generate"], "ray address"),
    ("datagen-merge-no-part", ["datagen", "merge", "{d}/folder"], "no part"),
    # train
    ("train-missing-data",
     ["train", "--data", "{d}/noset", "--task", "occupancy", "--arch", "small_cnn", "--epochs",
      "0+1", "--out", "{d}/run"], "noset"),
    ("train-unknown-task",
     ["train", "--data", "{d}/folder", "--task", "colour", "--arch", "small_cnn", "--epochs", "0+1",
      "--out", "{d}/run"], "task"),
    ("train-bad-epochs",
     ["train", "--data", "{d}/folder", "--task", "piece", "--arch", "small_cnn", "--epochs",
      "many", "--out", "{d}/run"], "epochs"),
    ("train-unknown-arch",
     ["train", "--data", "{d}/folder", "--task", "piece", "--arch", "resnet9000", "--epochs",
      "0+1", "--out", "{d}/run"], "resnet9000"),
    ("train-negative-seed",
     ["train", "--data", "{d}/folder", "--task", "piece", "--arch", "small_cnn", "--epochs",
      "0+1", "--seed", "-1", "--out", "{d}/run"], "seed"),
    ("train-nan-learning-rate",
     ["train", "--data", "{d}/folder", "--task", "piece", "--arch", "small_cnn", "--epochs",
      "0+1", "--lr-head", "nan", "--out", "{d}/run"], "lr-head"),
    ("train-out-under-sys",
     ["train", "--data", "{d}/folder", "--task", "piece", "--arch", "small_cnn", "--epochs",
      "0+1", "--out", "/sys/twin_run"], "/sys"),
    ("train-resume-nothing", ["train", "--resume", "--out", "{d}/folder"], "resume"),
    # play
    ("play-missing-engine", ["play", "--engine", "{d}/nostockfish", "--out", "{d}/game"],
     "nostockfish"),
    ("play-engine-not-executable", ["play", "--engine", "{d}/notes.txt", "--out", "{d}/game"],
     "executable"),
    ("play-both-human", ["play", "--white", "human", "--out", "{d}/game"], "both human"),
    ("play-check-without-belief",
     ["play", "--hand-eye-check", "--belief", "truth", "--out", "{d}/game"], "--hand-eye-check"),
    ("play-game-without-replay", ["play", "--game", "2", "--out", "{d}/game"], "--replay"),
    ("play-replay-not-a-pgn", ["play", "--replay", "{d}/notes.txt", "--out", "{d}/game"],
     "notes.txt"),
    ("play-resume-nothing", ["play", "--resume", "--out", "{d}/folder"], "resume"),
    # models
    ("models-export-runs-missing", ["models", "export", "--runs", "{d}/nothere", "--out", "{d}/m"],
     "no such folder"),
    ("models-export-no-checkpoint", ["models", "export", "--runs", "{d}/folder", "--out", "{d}/m"],
     "checkpoint"),
    ("models-info-folder-missing", ["models", "info", "--models", "{d}/nothere"],
     "models folder not found"),
    ("play-unreachable-fen", ["play", "--fen", TWO_KINGS, "--out", "{d}/game"], "king"),
    ("play-out-is-a-file", ["play", "--out", "{d}/notes.txt"], "notes.txt"),
    ("play-models-folder-missing", ["play", "--models", "{d}/nothere", "--out", "{d}/game"],
     "models folder not found"),
    ("play-models-missing-checkpoint",
     ["play", "--perception", "models", "--models", "{d}/folder", "--out", "{d}/game"],
     "checkpoint"),
    # finetune
    ("finetune-bad-key-squares",
     ["finetune", "--data", "{d}/folder", "--base", "{d}/folder", "--key-squares", "5x5",
      "--train-set", "d", "--epochs", "1+1", "--out", "{d}/ft"], "key-squares"),
    ("finetune-missing-base",
     ["finetune", "--data", "{d}/folder", "--base", "{d}/nomodel", "--key-squares", "3x3",
      "--train-set", "d", "--epochs", "1+1", "--out", "{d}/ft"], "nomodel"),
    ("finetune-neither-data-nor-photos", ["finetune", "--epochs", "1+1", "--out", "{d}/ft"],
     "needs --data and --base"),
    ("finetune-photos-folder-missing",
     ["finetune", "--photos", "{d}/nophotos", "--epochs", "0+1", "--out", "{d}/ft"], "nophotos"),
    ("finetune-photos-with-base",
     ["finetune", "--photos", "{d}/folder", "--base", "{d}/folder", "--epochs", "0+1",
      "--out", "{d}/ft"], "--base does not go with --photos"),
    ("finetune-photos-without-photos",
     ["finetune", "--photos", "{d}/folder", "--epochs", "0+1", "--out", "{d}/ft"],
     "no photo"),
]


def _snapshot(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture
def workdir(tmp_path: Path) -> Path:
    import cv2
    import numpy as np

    cv2.imwrite(str(tmp_path / "old.png"), np.full((36, 64, 3), 90, np.uint8))
    (tmp_path / "cam.json").write_text(json.dumps({"K": [[50, 0, 32], [0, 50, 18], [0, 0, 1]]}))
    (tmp_path / "notes.txt").write_text("not a PGN, an image or a camera\n")
    (tmp_path / "folder").mkdir()
    (tmp_path / "folder" / "kept.txt").write_text("kept\n")
    for task in ("occupancy", "piece"):  # a models folder that names its checkpoints
        (tmp_path / "models" / task).mkdir(parents=True)
        (tmp_path / "models" / task / "model.json").write_text("{}\n")
    return tmp_path


def test_the_table_covers_every_subcommand():
    from twin.cli import build_parser

    parser = build_parser()
    commands = set(parser._subparsers._group_actions[0].choices)
    assert commands <= {row[1][0] for row in ROWS if row[1]}
    assert len(ROWS) >= 40


@pytest.mark.parametrize("argv, keyword", [r[1:] for r in ROWS], ids=[r[0] for r in ROWS])
def test_bad_input_is_one_line_and_loses_nothing(argv, keyword, workdir, capsys, monkeypatch):
    monkeypatch.chdir(workdir)
    monkeypatch.setenv("TWIN_OFFLINE", "1")
    before = _snapshot(workdir)
    status = main([a.format(d=workdir) for a in argv])
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert status == EXIT_ERROR, err
    assert len(lines) == 1 and lines[0].startswith("twin: error: "), err
    assert keyword.lower() in lines[0].lower(), lines[0]
    assert _snapshot(workdir) == before
