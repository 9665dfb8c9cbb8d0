"""Recognition: the two-step outcomes as wired by the recognizer, labelled corners, and the
``twin recognize`` command end to end on an image whose classifiers were fitted to it.
"""

from __future__ import annotations

import json
from pathlib import Path

import chess
import cv2
import numpy as np
import pytest

from twin import config
from twin.cli import main
from twin.core.transforms import look_at_opencv
from twin.perception import legality
from twin.core.piece_classes import PIECE_CLASSES
from twin.perception.projection import geometry_from_corners, project_board
from twin.perception.recognize import Recognizer, find_checkpoint


class _Stub:
    """A classifier that answers from a placement, whatever the crops."""

    def __init__(self, task: str, placement: str):
        self.task = task
        self.classes = ("empty", "occupied") if task == "occupancy" else PIECE_CLASSES
        self.board = chess.BaseBoard(placement)
        self.calls: list[int] = []

    def answer(self, squares):
        out = np.zeros((len(squares), len(self.classes)))
        for row, sq in enumerate(squares):
            piece = self.board.piece_at(sq)
            if self.task == "occupancy":
                out[row, int(piece is not None)] = 1.0
            elif piece is None:  # asked about an empty square: no opinion
                out[row] = 1.0 / 12
            else:
                out[row, self.classes.index(piece.symbol())] = 0.9
                out[row, (self.classes.index(piece.symbol()) + 1) % 12] = 0.1
        return out


def _stub_recognizer(monkeypatch, placement: str, decode: str = "argmax") -> Recognizer:
    rec = Recognizer.__new__(Recognizer)
    rec.threshold, rec.decode = 0.5, decode
    occ, pce = _Stub("occupancy", placement), _Stub("piece", placement)
    rec.occupancy, rec.piece = occ, pce
    from twin.perception import crops

    state = {}

    def occ_crops(image, geometry, squares=chess.SQUARES):
        return list(squares)

    def piece_crops(image, geometry, squares=chess.SQUARES):
        state["piece_squares"] = list(squares)
        return list(squares)

    monkeypatch.setattr(crops, "occupancy_crops", occ_crops)
    monkeypatch.setattr(crops, "piece_crops", piece_crops)
    occ.predict_proba = lambda squares: occ.answer(squares)
    pce.predict_proba = lambda squares: pce.answer(squares)
    rec._state = state
    return rec


IMAGE = np.zeros((8, 8, 3), np.uint8)


def test_reading_a_valid_start_position(monkeypatch):
    rec = _stub_recognizer(monkeypatch, chess.STARTING_BOARD_FEN)
    reading = rec.read(IMAGE, None)
    assert reading.outcome == "ok" and isinstance(reading.position, legality.Valid)
    assert reading.recognition.placement_fen == chess.STARTING_BOARD_FEN
    assert sorted(rec._state["piece_squares"]) == sorted(chess.BaseBoard().piece_map())
    d = reading.to_dict()
    assert d["fen"] == chess.STARTING_FEN
    assert d["squares"]["e1"]["pieces"]["K"] == pytest.approx(0.9)
    assert "pieces" not in d["squares"]["e4"]


def test_valid_decoding_classifies_every_square_and_mends_a_second_king(monkeypatch):
    rec = _stub_recognizer(monkeypatch, "4k3/8/8/8/8/8/8/3KK3", decode="valid")
    pce = rec.piece
    base = pce.answer

    def answer(squares):  # d1 is a queen whose crown reads as a king's cross
        out = base(squares)
        for row, sq in enumerate(squares):
            if sq == chess.D1:
                out[row] = 0.0
                out[row, PIECE_CLASSES.index("K")], out[row, PIECE_CLASSES.index("Q")] = 0.6, 0.4
        return out

    pce.predict_proba = answer
    reading = rec.read(IMAGE, None)
    assert sorted(rec._state["piece_squares"]) == list(range(64))
    assert reading.recognition.placement_fen == "4k3/8/8/8/8/8/8/3QK3"
    assert reading.outcome == "ok"
    rec.decode = "argmax"
    assert rec.read(IMAGE, None).outcome == "retry"  # two white kings


def test_an_unknown_decoder_is_named():
    from twin.errors import RecognitionInputError

    with pytest.raises(RecognitionInputError, match="decoder"):
        Recognizer("nowhere", decode="beam")


def test_no_king_is_a_retry(monkeypatch):
    rec = _stub_recognizer(monkeypatch, "8/8/8/8/8/8/8/4K3")
    reading = rec.read(IMAGE, None)
    assert reading.outcome == "retry"
    assert any("king" in r.lower() for r in reading.to_dict()["retry_reasons"])


def test_castling_is_found_and_a_jump_halts(monkeypatch):
    before = chess.Board("r3k2r/8/8/8/8/8/8/R3K2R w KQkq - 0 1")
    after = before.copy()
    after.push_san("O-O")
    rec = _stub_recognizer(monkeypatch, after.board_fen())
    reading = rec.read(IMAGE, None, previous=before)
    assert isinstance(reading.move, legality.MoveFound) and reading.move.san == "O-O"
    assert reading.to_dict()["move"]["uci"] == "e1g1"
    rec = _stub_recognizer(monkeypatch, "r3k2r/8/8/8/8/8/8/R5KR")  # king to g1, rook stayed
    reading = rec.read(IMAGE, None, previous=before)
    assert reading.outcome == "halt" and "e1" in reading.to_dict()["halt"]["differing_squares"]


def test_promotion_and_en_passant_are_explained(monkeypatch):
    before = chess.Board("8/4P3/8/3pP3/8/8/8/4K2k w - d6 0 1")
    for san in ("e8=Q", "exd6"):
        after = before.copy()
        after.push_san(san)
        rec = _stub_recognizer(monkeypatch, after.board_fen())
        reading = rec.read(IMAGE, None, previous=before)
        assert isinstance(reading.move, legality.MoveFound) and reading.move.san.startswith(san[:4])


def test_geometry_from_corners_matches_the_projection():
    K = np.array([[900.0, 0, 640], [0, 900, 360], [0, 0, 1]])
    T = look_at_opencv(np.array([0.05, 0.1, 0.6]), np.array([0.0, 0.4, 0.0]))
    pose = config.BoardPose(x=0.0, y=0.4, yaw=0.1)
    truth = project_board(pose, K, T)
    mine = geometry_from_corners(truth.corners_px)
    np.testing.assert_allclose(mine.grid_px, truth.grid_px, atol=1e-6)
    np.testing.assert_allclose(mine.squares_px, truth.squares_px, atol=1e-6)
    with pytest.raises(ValueError):
        geometry_from_corners(np.zeros((3, 2)))


def test_missing_models_are_named(tmp_path):
    from twin.perception.errors import CheckpointError

    with pytest.raises(CheckpointError, match="occupancy"):
        find_checkpoint(tmp_path, "occupancy")
    with pytest.raises(CheckpointError):
        Recognizer(tmp_path)


@pytest.mark.slow
def test_recognize_command_reads_the_image_its_models_were_fitted_to(tmp_path, capsys):
    """Classifiers fitted to one rendered image read it back exactly through the command: the
    recognizer cuts the very crops the data set's reader cut for training."""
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
