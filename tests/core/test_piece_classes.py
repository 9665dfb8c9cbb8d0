"""Tests of twin.core.piece_classes: the stored label order and the classifiers' two orders."""

import chess

from twin.core.piece_classes import CHESSCOG_PIECE_CLASSES, LABEL_SYMBOLS, PIECE_CLASSES

SYMBOLS = set("PNBRQKpnbrqk")


def test_the_label_order_is_python_chess_piece_types_white_first():
    assert set(LABEL_SYMBOLS) == SYMBOLS and len(LABEL_SYMBOLS) == 12
    expected = [chess.Piece(t, c).symbol() for c in (chess.WHITE, chess.BLACK)
                for t in chess.PIECE_TYPES]
    assert list(LABEL_SYMBOLS) == expected


def test_the_twins_classes_are_the_symbols_sorted_by_code_point():
    assert set(PIECE_CLASSES) == SYMBOLS and len(PIECE_CLASSES) == 12
    assert list(PIECE_CLASSES) == sorted(SYMBOLS)


def test_chesscogs_classes_follow_its_sorted_folder_names():
    def folder(symbol):  # chesscog's class folder name, e.g. "white_knight"
        piece = chess.Piece.from_symbol(symbol)
        return f"{chess.COLOR_NAMES[piece.color]}_{chess.piece_name(piece.piece_type)}"

    names = {s: folder(s) for s in SYMBOLS}
    assert list(CHESSCOG_PIECE_CLASSES) == sorted(SYMBOLS, key=lambda s: names[s])
    assert CHESSCOG_PIECE_CLASSES[:6] == tuple(s.lower() for s in PIECE_CLASSES[:6])
