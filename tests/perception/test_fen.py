"""Tests of twin.perception.fen: the placement assembled from per-square probabilities."""

from __future__ import annotations

import chess
import numpy as np
import pytest

from twin.core.piece_classes import CHESSCOG_PIECE_CLASSES, LABEL_SYMBOLS, PIECE_CLASSES
from twin.errors import RecognitionInputError
from twin.perception.fen import (
    assemble_placement,
    class_index,
    class_to_piece,
    piece_to_class,
)


def _arrays_for(board: chess.BaseBoard, classes=PIECE_CLASSES, sure: float = 0.9):
    """Occupancy and class probabilities that say ``board`` with confidence ``sure``."""
    occupancy = np.full(64, 1.0 - sure)
    pieces = np.full((64, len(classes)), (1.0 - sure) / (len(classes) - 1))
    for square, piece in board.piece_map().items():
        occupancy[square] = sure
        pieces[square] = (1.0 - sure) / (len(classes) - 1)
        pieces[square, class_index(piece, classes)] = sure
    return occupancy, pieces


def test_class_order_is_sorted_fen_symbols():
    assert PIECE_CLASSES == tuple(sorted(LABEL_SYMBOLS))
    assert PIECE_CLASSES[:6] == ("B", "K", "N", "P", "Q", "R")
    assert sorted(CHESSCOG_PIECE_CLASSES) == sorted(PIECE_CLASSES)
    assert CHESSCOG_PIECE_CLASSES[0] == "b"  # black_bishop sorts first among chesscog's names


def test_class_piece_round_trip():
    for name in PIECE_CLASSES:
        assert piece_to_class(class_to_piece(name)) == name
    assert class_to_piece("white_knight") == chess.Piece(chess.KNIGHT, chess.WHITE)
    assert class_to_piece("black_queen") == chess.Piece(chess.QUEEN, chess.BLACK)
    assert class_index(chess.Piece(chess.PAWN, chess.BLACK)) == 9
    for bad in ["x", "", "white_dragon", "KK", "green_king"]:
        with pytest.raises(RecognitionInputError):
            class_to_piece(bad)


@pytest.mark.parametrize("fen", [chess.STARTING_BOARD_FEN, "8/8/8/8/8/8/8/8",
                                 "r3k2r/pppq1ppp/2n2n2/4p3/4P3/2N2N2/PPPQ1PPP/R3K2R",
                                 "1r2k3/2P5/8/8/8/8/5p2/3K2R1"])
@pytest.mark.parametrize("classes", [PIECE_CLASSES, CHESSCOG_PIECE_CLASSES])
def test_assembles_the_placement(fen, classes):
    board = chess.BaseBoard(fen)
    recognition = assemble_placement(*_arrays_for(board, classes), classes=classes)
    assert recognition.placement_fen == fen
    assert recognition.board_map == board.piece_map()
    assert recognition.board() == board
    assert recognition.occupied.tolist() == [board.piece_at(s) is not None for s in chess.SQUARES]


def test_square_indexing_is_python_chess():
    occupancy = np.zeros(64)
    pieces = np.zeros((64, 12))
    occupancy[chess.A1] = 0.99
    pieces[chess.A1, PIECE_CLASSES.index("R")] = 1.0
    occupancy[chess.H8] = 0.99
    pieces[chess.H8, PIECE_CLASSES.index("k")] = 1.0
    recognition = assemble_placement(occupancy, pieces)
    assert recognition.placement_fen == "7k/8/8/8/8/8/8/R7"


def test_probabilities_of_the_chosen_labels():
    occupancy = np.full(64, 0.2)
    pieces = np.full((64, 12), 0.05)
    occupancy[chess.E4] = 0.8
    pieces[chess.E4, PIECE_CLASSES.index("Q")] = 0.6
    recognition = assemble_placement(occupancy, pieces)
    assert recognition.placement_fen == "8/8/8/8/4Q3/8/8/8"
    assert recognition.square_probabilities[chess.E4] == pytest.approx(0.8 * 0.6)
    assert recognition.square_probabilities[chess.A1] == pytest.approx(0.8)
    assert recognition.piece_probabilities[chess.E4] == pytest.approx(0.6)
    assert np.isnan(recognition.piece_probabilities[chess.A1])
    assert recognition.least_certain(1) == [chess.E4]
    with pytest.raises(ValueError):
        recognition.square_probabilities[0] = 1.0  # read-only


def test_threshold():
    occupancy = np.zeros(64)
    occupancy[chess.D4] = 0.5
    occupancy[chess.D5] = 0.45
    pieces = np.zeros((64, 12))
    pieces[:, PIECE_CLASSES.index("p")] = 1.0
    # Strictly above the threshold: a tie is empty, as chesscog's arg max over [empty, occupied].
    assert assemble_placement(occupancy, pieces).placement_fen == "8/8/8/8/8/8/8/8"
    fen = lambda t: assemble_placement(occupancy, pieces, threshold=t).placement_fen  # noqa: E731
    assert fen(0.49) == "8/8/8/8/3p4/8/8/8"
    assert fen(0.4) == "8/8/8/3p4/3p4/8/8/8"
    assert fen(1.0) == fen(0.5) == "8/8/8/8/8/8/8/8"


def test_piece_rows_of_empty_squares_are_ignored():
    occupancy = np.zeros(64)
    pieces = np.zeros((64, 12))
    pieces[:, PIECE_CLASSES.index("K")] = 1.0
    assert assemble_placement(occupancy, pieces).board_map == {}


def test_argmax_tie_takes_the_first_class():
    occupancy = np.ones(64) * 0.0
    occupancy[chess.C3] = 1.0
    pieces = np.full((64, 12), 0.5)
    assert assemble_placement(occupancy, pieces).board_map == {chess.C3: class_to_piece("B")}


@pytest.mark.parametrize(
    ("occupancy", "pieces", "kwargs"),
    [
        (np.zeros(63), np.zeros((64, 12)), {}),
        (np.zeros(64), np.zeros((64, 13)), {}),
        (np.zeros((8, 8)), np.zeros((64, 12)), {}),
        (np.full(64, np.nan), np.zeros((64, 12)), {}),
        (np.full(64, 2.0), np.zeros((64, 12)), {}),
        (np.zeros(64), np.full((64, 12), -1.0), {}),
        (np.zeros(64), np.zeros((64, 12)), {"threshold": 1.5}),
        (np.zeros(64), np.zeros((64, 12)), {"classes": ("K",) * 12}),
        (np.zeros(64), np.zeros((64, 12)), {"classes": ("X",) * 12}),
    ],
)
def test_bad_inputs_are_typed_errors(occupancy, pieces, kwargs):
    with pytest.raises(RecognitionInputError):
        assemble_placement(occupancy, pieces, **kwargs)


def test_fewer_classes_are_allowed():
    classes = ("K", "k")
    occupancy = np.zeros(64)
    occupancy[[chess.E1, chess.E8]] = 1.0
    pieces = np.zeros((64, 2))
    pieces[chess.E1, 0] = pieces[chess.E8, 1] = 1.0
    recognition = assemble_placement(occupancy, pieces, classes=classes)
    assert recognition.placement_fen == "4k3/8/8/8/8/8/8/4K3"
