"""Tests of twin.core.piece_square_protocol: the real piece-square set's layouts and subsets."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import chess
import pytest

from twin.core import piece_square_protocol as psp
from twin.errors import TwinError

P = chess.Piece.from_symbol


def _at(c: int, r: int, name: str) -> chess.Piece | None:
    return psp.layout(c, r).piece_at(chess.parse_square(name))


# --------------------------------------------------------------------------------------------
# Layouts and labels
# --------------------------------------------------------------------------------------------
def test_start_layout_c0_r0():
    board = psp.layout(0, 0)
    assert psp.layout_fen(0, 0) == psp.START_LAYOUT
    # File a, ranks 1..8 (FEN ranks 8..1 read upwards): R p r P R P . p
    expected = ["R", "p", "r", "P", "R", "P", None, "p"]
    assert [board.piece_at(chess.square(0, rank)) for rank in range(8)] == [
        None if s is None else P(s) for s in expected]
    assert board.piece_at(chess.E1) == P("K") and board.piece_at(chess.D1) == P("Q")
    assert board.piece_at(chess.E3) == P("k") and board.piece_at(chess.E7) == P("k")
    assert len(board.piece_map()) == 63


def test_column_shift_moves_files_towards_h():
    assert _at(1, 0, "b1") == _at(0, 0, "a1") == P("R")
    assert _at(1, 0, "c1") == _at(0, 0, "b1") == P("N")
    assert _at(1, 0, "f1") == P("K")  # e1's king
    assert _at(1, 0, "a1") == _at(0, 0, "h1")  # the h-file wraps round to a
    assert _at(1, 0, "b7") is None and _at(1, 0, "a7") == P("r")
    assert _at(7, 0, "h7") is None


def test_row_shift_moves_ranks_up():
    # C0_R1: rank 2 holds rank 1's content, rank 1 holds rank 8's.
    assert psp.layout_fen(0, 1) == (
        "1nbqkbnr/PPPPPPPP/RNBQKBNR/PPPPPPPP/rnbqkbnr/pppppppp/RNBQKBNR/pppppppp")
    assert _at(0, 1, "a2") == P("R") and _at(0, 1, "e2") == P("K")
    assert _at(0, 1, "a8") is None
    assert _at(0, 3, "a4") == P("R")  # three ranks up


def test_combined_shift():
    # C3_R2: the empty a7 goes three files right, two ranks up (wrapping): d1.
    board = psp.layout(3, 2)
    assert [chess.square_name(s) for s in chess.SQUARES if board.piece_at(s) is None] == ["d1"]
    assert board.piece_at(chess.H4) == _at(0, 0, "e2") == P("p")
    assert board.piece_at(chess.H3) == P("K")  # e1 -> h3
    for c in range(8):
        for r in range(4):
            assert Counter(psp.layout(c, r).piece_map().values()) == Counter(
                psp.layout(0, 0).piece_map().values())


def test_rotation_degrees():
    king, knight, rook = P("K"), P("n"), P("R")
    assert [psp.rotation_deg(king, k) for k in range(5)] == [0, 45, 90, 90, 90]
    assert [psp.rotation_deg(knight, k) for k in range(5)] == [0, 45, 90, 135, 180]
    assert [psp.rotation_deg(rook, k) for k in range(5)] == [0] * 5
    with pytest.raises(psp.ImageNameError):
        psp.rotation_deg(king, 5)


def test_label_for_image():
    fen, yaw = psp.label_for_image("img_C0_R0_r3.png")
    assert fen == psp.START_LAYOUT
    assert set(yaw) == set(psp.layout(0, 0).piece_map())
    assert yaw[chess.E1] == 90 and yaw[chess.B1] == 135 and yaw[chess.G7] == 135
    assert yaw[chess.A1] == 0 and yaw[chess.D1] == 0 and yaw[chess.A2] == 0
    fen, yaw = psp.label_for_image("img_C1_R1_r1.png")
    assert fen == psp.layout_fen(1, 1)
    assert yaw[chess.F2] == 45  # e1's king, one file right, one rank up
    assert yaw[chess.C2] == 45 and yaw[chess.D2] == 0  # b1's knight, c1's bishop
    assert all(v == 0 for v in psp.label_for_image("img_C5_R2_r0.png")[1].values())


def test_image_names():
    names = psp.all_image_names()
    assert len(names) == len(set(names)) == 160
    assert names[0] == "img_C0_R0_r0.png" and names[-1] == "img_C7_R3_r4.png"
    for name in names:
        c, r, k = psp.parse_image_name(name)
        assert psp.image_name(c, r, k) == name
    assert psp.parse_image_name("img_C3_R2_r4.png") == psp.ImageId(3, 2, 4)
    assert psp.parse_image_name(Path("/data/real/img_C7_R0_r1.png")) == (7, 0, 1)


@pytest.mark.parametrize("bad", ["img_C8_R0_r0.png", "img_C0_R4_r0.png", "img_C0_R0_r5.png",
                                 "img_C0_R0_r0.jpg", "C0_R0_r0.png", "img_C01_R0_r0.png",
                                 "img_c0_R0_r0.png", "img_C0_R0_r0.png.bak", "", 7])
def test_bad_names_are_typed_errors(bad):
    with pytest.raises(psp.ImageNameError) as info:
        psp.parse_image_name(bad)
    assert isinstance(info.value, TwinError)
    assert isinstance(info.value, ValueError)


@pytest.mark.parametrize(("c", "r"), [(-1, 0), (8, 0), (0, 4), (0, -1), (0.5, 0)])
def test_bad_layout_indices(c, r):
    with pytest.raises(psp.ImageNameError):
        psp.layout(c, r)


# --------------------------------------------------------------------------------------------
# Subsets
# --------------------------------------------------------------------------------------------
def test_subset_d():
    d = psp.subset_d()
    assert len(d) == 2048
    assert len({(s.image_name, s.square) for s in d}) == 2048
    assert {psp.parse_image_name(s.image_name).k for s in d} == {0}
    assert len({s.image_name for s in d}) == 32
    assert sum(s.piece is None for s in d) == 32
    assert all(s.shift == (0.0, 0.0) and s.yaw_deg == 0.0 for s in d)
    for s in d[:: 97]:
        fen, _ = psp.label_for_image(s.image_name)
        assert chess.BaseBoard(fen).piece_at(s.square) == s.piece


def test_subset_d_coverage():
    cover = psp.d_coverage()
    for symbol in "NBRQKnbrqk":
        assert cover[P(symbol)] == frozenset(chess.SQUARES), symbol
    ranks = lambda squares: sorted({chess.square_rank(s) + 1 for s in squares})  # noqa: E731
    assert ranks(set(chess.SQUARES) - cover[P("P")]) == [2, 3]
    assert ranks(set(chess.SQUARES) - cover[P("p")]) == [6, 7]


def test_subset_r():
    r = psp.subset_r()
    assert len(r) == 1280
    assert len({(s.image_name, s.square) for s in r}) == 1280
    assert {s.piece.piece_type for s in r} == {chess.KING, chess.KNIGHT}
    by_k = Counter(psp.parse_image_name(s.image_name).k for s in r)
    assert by_k == {1: 32 * 12, 2: 32 * 12, 3: 32 * 8, 4: 32 * 8}
    kings = [s for s in r if s.piece.piece_type == chess.KING]
    assert len(kings) == 32 * 4 * 2 and {s.yaw_deg for s in kings} == {45, 90}
    knights = [s for s in r if s.piece.piece_type == chess.KNIGHT]
    assert Counter(s.yaw_deg for s in knights) == {45: 256, 90: 256, 135: 256, 180: 256}
    for s in r[:: 53]:
        fen, yaw = psp.label_for_image(s.image_name)
        assert chess.BaseBoard(fen).piece_at(s.square) == s.piece and yaw[s.square] == s.yaw_deg


def test_subset_s():
    s = psp.subset_s()
    assert len(s) == 8192
    assert Counter(x.shift for x in s) == {shift: 2048 for shift in psp.QUARTER_SHIFTS}
    assert set(psp.QUARTER_SHIFTS) == {(0, 0.25), (0, -0.25), (-0.25, 0), (0.25, 0)}
    assert {(x.image_name, x.square) for x in s} == {
        (x.image_name, x.square) for x in psp.subset_d()}


# --------------------------------------------------------------------------------------------
# Key squares and fine-tuning splits
# --------------------------------------------------------------------------------------------
def test_key_squares():
    names = lambda kind: sorted(chess.square_name(s) for s in psp.key_squares(kind))  # noqa: E731
    assert names("3x3") == ["a1", "a4", "a8", "e1", "e4", "e8", "h1", "h4", "h8"]
    assert len(psp.key_squares("4x4")) == 16
    assert psp.key_squares("3x3") <= psp.key_squares("4x4")
    assert {chess.square_name(s)[0] for s in psp.key_squares("4x4")} == set("adeh")
    assert {chess.square_name(s)[1] for s in psp.key_squares("4x4")} == set("1458")
    with pytest.raises(psp.PieceSquareError):
        psp.key_squares("5x5")


def _ids(items):
    return {(s.image_name, s.square) for s in items}


@pytest.mark.parametrize("kind", ["3x3", "4x4"])
@pytest.mark.parametrize("train_set", ["d", "d+r", "d+rr"])
def test_finetune_split(kind, train_set):
    keys = psp.key_squares(kind)
    split = psp.finetune_split(kind, train_set, seed=3)
    pool = psp.training_pool(train_set)
    train, val, test = _ids(split.train), _ids(split.val), _ids(split.test)
    assert len(train) == len(split.train) and len(val) == len(split.val)
    assert not (train & val or train & test or val & test)
    assert train | val | test == _ids(pool)
    assert all(s.square in keys for s in split.train)
    assert not any(s.square in keys for s in split.val + split.test)
    assert len(split.train) == sum(s.square in keys for s in pool)
    # 20:80, the D part and the rotated part each rounded.
    rest_d = (64 - len(keys)) * 32
    val_d = sum(s.yaw_deg == 0 and psp.parse_image_name(s.image_name).k == 0 for s in split.val)
    assert val_d == round(0.2 * rest_d)
    assert abs(len(split.val) - 0.2 * (len(split.val) + len(split.test))) <= 1
    # Deterministic in the seed.
    again = psp.finetune_split(kind, train_set, seed=3)
    assert again == split
    assert psp.finetune_split(kind, train_set, seed=4).val != split.val


def test_finetune_split_sizes():
    sizes = {(kind, t): tuple(len(x) for x in (sp.train, sp.val, sp.test))
             for kind in ("3x3", "4x4") for t in ("d", "d+r", "d+rr")
             for sp in [psp.finetune_split(kind, t, seed=0)]}
    assert sizes[("3x3", "d")] == (9 * 32, 352, 1408)
    assert sizes[("4x4", "d")] == (16 * 32, 307, 1229)
    assert len(psp.training_pool("d+r")) == 2048 + 640
    assert len(psp.training_pool("d+rr")) == 2048 + 1280
    for kind in ("3x3", "4x4"):
        assert sum(sizes[(kind, "d+rr")]) == 2048 + 1280


def test_d_validation_is_shared_between_sets():
    d = _ids(psp.finetune_split("4x4", "d", seed=1).val)
    assert d <= _ids(psp.finetune_split("4x4", "d+r", seed=1).val)
    assert d <= _ids(psp.finetune_split("4x4", "d+rr", seed=1).val)


def test_bad_training_set():
    with pytest.raises(psp.PieceSquareError):
        psp.finetune_split("3x3", "r", seed=0)
