"""Recognition (twin.perception.recognize): the two-step outcomes as wired by the recognizer, and
the models folder. (The ``twin recognize`` command: test_perception_commands.py.)
"""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.core.piece_classes import PIECE_CLASSES
from twin.perception import legality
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
    rec.threshold, rec.decode, rec.any_side = 0.5, decode, False
    occ, pce = _Stub("occupancy", placement), _Stub("piece", placement)
    rec.occupancy, rec.piece = occ, pce
    from twin.perception import crops

    state = {}

    def occ_crops(image, geometry, squares=chess.SQUARES):
        return list(squares)

    def cut_piece_crops(top_view, squares=chess.SQUARES):
        squares = [int(sq) for sq in squares]
        state.setdefault("piece_batches", []).append(squares)
        state["piece_squares"] = sorted(sq for batch in state["piece_batches"] for sq in batch)
        return squares

    monkeypatch.setattr(crops, "occupancy_crops", occ_crops)
    monkeypatch.setattr(crops, "piece_top_view", lambda image, geometry: None)
    monkeypatch.setattr(crops, "cut_piece_crops", cut_piece_crops)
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


def test_valid_decoding_screens_the_empty_squares_and_mends_a_second_king(monkeypatch):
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
    # The empty squares (occupancy 0) cannot change the placement: only the occupied ones are seen.
    assert rec._state["piece_squares"] == [chess.D1, chess.E1, chess.E8]
    assert list(np.flatnonzero(reading.classified)) == [chess.D1, chess.E1, chess.E8]
    assert reading.recognition.placement_fen == "4k3/8/8/8/8/8/8/3QK3"
    assert reading.outcome == "ok"
    rec.decode = "argmax"
    assert rec.read(IMAGE, None).outcome == "retry"  # two white kings


def test_valid_decoding_classifies_the_other_squares_when_a_king_may_stand_there(monkeypatch):
    from twin.perception import recognize

    readings = {}
    for screen in (recognize.PIECE_SCREEN, 0.0):  # the screen, and every square classified
        monkeypatch.setattr(recognize, "PIECE_SCREEN", screen)
        rec = _stub_recognizer(monkeypatch, "4k3/8/8/8/8/8/8/4K3", decode="valid")
        occ = rec.occupancy
        base = occ.answer

        def answer(squares, base=base):  # the black king on e8 is nearly missed
            out = base(squares)
            out[list(squares).index(chess.E8)] = (0.99, 0.01)
            return out

        occ.predict_proba = answer
        readings[screen] = rec.read(IMAGE, None)
        assert rec._state["piece_batches"][0] == ([chess.E1] if screen else list(range(64)))
        assert rec._state["piece_squares"] == list(range(64))
    screened, full = readings.values()
    assert screened.recognition.placement_fen == full.recognition.placement_fen == "4k3/8/8/8/8/8/8/4K3"
    assert screened.classified.all()
    assert np.array_equal(screened.pieces, full.pieces)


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


def test_missing_models_are_named(tmp_path):
    from twin.perception.errors import CheckpointError

    with pytest.raises(CheckpointError, match="occupancy"):
        find_checkpoint(tmp_path, "occupancy")
    with pytest.raises(CheckpointError):
        Recognizer(tmp_path)
