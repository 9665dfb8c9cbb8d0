"""The real piece-square set of the paper's supplement (Part B) and its protocol, as data.

The real robot's fine-tuning set is 160 photos of one board (SPEC, "The real piece-square set"):
a start layout whose rows are shifted towards higher ranks (R0..R3) and whose columns are shifted
from a to h (C0..C7), five photos per layout with kings and knights turned in between. This module
names those photos, labels them (placement and the yaw of every piece) and cuts them into the
paper's subsets and fine-tuning splits. It renders nothing; the twin's renderer can reproduce the
set from these labels.

Readings of the protocol (the supplement gives the procedure in words; these make it exact):

* **Layouts.** Shifting rows "towards higher ranks" by ``r`` moves every rank's content up ``r``
  ranks cyclically: rank ``i`` content goes to rank ``(i + r) mod 8`` (ranks 0-based, rank 1 = 0;
  the content of rank 8 wraps round to rank 1). Shifting columns by ``c`` moves every file's
  content ``c`` files towards h cyclically (the h-file's content wraps round to the a-file).
  Row and column shifts commute, so the layout of ``img_C{c}_R{r}_*`` depends on ``(c, r)`` only,
  whatever order the photos were taken in.
* **Rotations.** Photo ``r0`` shows every piece unrotated; ``r1`` and ``r2`` turn kings and knights
  by about 45 deg each time; ``r3`` and ``r4`` turn the knights twice more while the kings stay.
  Yaw in degrees: kings 0, 45, 90, 90, 90 and knights 0, 45, 90, 135, 180 for ``r0..r4``; other
  pieces 0. Positive yaw is anticlockwise seen from above (the supplement gives no sense).
* **Subset D** (2,048): every square of every ``r0`` photo, 32 layouts x 64 squares, with the 32
  sub-images of the one empty square (the start layout has no piece on a7).
* **Subset R** (1,280): the sub-images of a king or knight in the photo where it was just turned:
  kings and knights in ``r1`` and ``r2`` (12 pieces), knights in ``r3`` and ``r4`` (8 pieces), per
  layout: 32 x (2 x 12 + 2 x 8) = 1,280. (Counting the kings of ``r3``/``r4`` again, which stand
  as in ``r2``, would give 1,536, not the paper's figure.)
* **Subset S** (8,192): every D sub-image with the crop window moved a quarter square up, down,
  left or right: 2,048 x 4. Shifts are in squares in the board frame: ``dx`` towards the h-file,
  ``dy`` towards rank 8 ("up" on the top-down warped board seen from White).
* **Training sets.** ``d`` is D; ``r`` adds the R sub-images whose piece is turned by a multiple of
  90 deg (kings at 90, knights at 90 and 180: 640 sub-images); ``rr`` adds all of R (turns in
  steps of 45 and 90 deg). This reading of the SPEC's "r (90 deg rotations), rr (45 and 90 deg)"
  is the doubtful one: a literal "exactly 90" / "45 or 90" would give 384 / 768.
* **Splits.** Training takes the chosen set's sub-images on the key squares; the sub-images of the
  remaining squares are shuffled (seeded) and cut 20:80 into validation and test, the D part and
  the rotated part separately, so that ``d``'s validation images are also in ``d+r``'s.

Coverage ("every piece-square pair at least once", SPEC). A square sees the content of only four
consecutive ranks of the start layout. With these readings D shows every knight, bishop, rook,
queen and king of both colours on all 64 squares, but white pawns on 48 squares only (never on
ranks 2 and 3) and black pawns on 48 (never on ranks 6 and 7); the opposite row direction misses
other pawn squares (white on ranks 7-8, black on 3-4). No reading of four row shifts covers every
pawn-square pair; :func:`d_coverage` gives the pairs.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass
from pathlib import PurePath
from typing import Literal, NamedTuple

import chess

from twin.errors import TwinError

__all__ = [
    "START_LAYOUT",
    "COLUMN_SHIFTS",
    "ROW_SHIFTS",
    "ROTATION_STEPS",
    "KING_YAW_DEG",
    "KNIGHT_YAW_DEG",
    "QUARTER_SHIFTS",
    "PieceSquareError",
    "ImageNameError",
    "ImageId",
    "SubImage",
    "Split",
    "shifted_square",
    "layout",
    "layout_fen",
    "rotation_deg",
    "image_name",
    "parse_image_name",
    "label_for_image",
    "all_image_names",
    "subset_d",
    "subset_r",
    "subset_s",
    "d_coverage",
    "key_squares",
    "training_pool",
    "finetune_split",
]

#: The start layout (FEN ranks 8 to 1). 63 pieces: a7 is empty.
START_LAYOUT = "pppppppp/1nbqkbnr/PPPPPPPP/RNBQKBNR/PPPPPPPP/rnbqkbnr/pppppppp/RNBQKBNR"
COLUMN_SHIFTS = 8  # C0..C7
ROW_SHIFTS = 4  # R0..R3
ROTATION_STEPS = 5  # r0..r4
#: Yaw (deg) of kings and knights in photos r0..r4.
KING_YAW_DEG = (0.0, 45.0, 90.0, 90.0, 90.0)
KNIGHT_YAW_DEG = (0.0, 45.0, 90.0, 135.0, 180.0)
#: The four crop-window shifts of subset S, (dx, dy) in squares: up, down, left, right.
QUARTER_SHIFTS: tuple[tuple[float, float], ...] = ((0.0, 0.25), (0.0, -0.25), (-0.25, 0.0),
                                                   (0.25, 0.0))
#: Key squares for fine-tuning: files x ranks.
_KEY_GRIDS = {"3x3": ("aeh", "148"), "4x4": ("adeh", "1458")}
#: Validation share of the non-key squares' sub-images (the rest is test).
VAL_SHARE = 0.2

_NAME = re.compile(r"img_C(\d+)_R(\d+)_r(\d+)\.png")

KeyGrid = Literal["3x3", "4x4"]
TrainSet = Literal["d", "d+r", "d+rr"]


class PieceSquareError(TwinError, ValueError):
    """An argument outside the piece-square protocol (name, index, key-square grid, set)."""


class ImageNameError(PieceSquareError):
    """A photo name, or a layout / rotation index, outside the protocol."""


class ImageId(NamedTuple):
    """The indices of one photo: column shift ``c``, row shift ``r``, rotation step ``k``."""

    c: int
    r: int
    k: int


@dataclass(frozen=True)
class SubImage:
    """One square of one photo.

    Attributes:
        image_name: The photo, ``img_C{c}_R{r}_r{k}.png``.
        square: The square (python-chess numbering).
        piece: The piece on it, None if empty.
        shift: Crop-window shift (dx, dy) in squares (see the module docstring); (0, 0) unshifted.
        yaw_deg: The piece's yaw in the photo (0 for empty squares and unrotated pieces).
    """

    image_name: str
    square: chess.Square
    piece: chess.Piece | None
    shift: tuple[float, float] = (0.0, 0.0)
    yaw_deg: float = 0.0


@dataclass(frozen=True)
class Split:
    """A fine-tuning split of sub-images: train, validation, test (disjoint)."""

    train: list[SubImage]
    val: list[SubImage]
    test: list[SubImage]


# ------------------------------------------------------------------------------------------
# Layouts, rotations, names, labels
# ------------------------------------------------------------------------------------------
def _check_index(label: str, value: int, count: int) -> None:
    if not isinstance(value, int) or isinstance(value, bool) or not 0 <= value < count:
        raise ImageNameError(f"{label} index must be an integer in 0..{count - 1}, got {value!r}")


def shifted_square(square: chess.Square, c: int, r: int) -> chess.Square:
    """Return where the content of ``square`` of the start layout is in layout (c, r)."""
    return chess.square((chess.square_file(square) + c) % 8, (chess.square_rank(square) + r) % 8)


def layout(c: int, r: int) -> chess.BaseBoard:
    """Return the placement of layout ``C{c}_R{r}`` (the start layout, shifted).

    Raises:
        ImageNameError: ``c`` not in 0..7 or ``r`` not in 0..3.
    """
    _check_index("column shift C", c, COLUMN_SHIFTS)
    _check_index("row shift R", r, ROW_SHIFTS)
    start = chess.BaseBoard(START_LAYOUT)
    board = chess.BaseBoard(None)
    for square, piece in start.piece_map().items():
        board.set_piece_at(shifted_square(square, c, r), piece)
    return board


def layout_fen(c: int, r: int) -> str:
    """Return the placement FEN of layout ``C{c}_R{r}``."""
    return layout(c, r).board_fen()


def rotation_deg(piece: chess.Piece, k: int) -> float:
    """Return the yaw in degrees of a piece in photo ``r{k}`` (see the module docstring).

    Raises:
        ImageNameError: ``k`` not in 0..4.
    """
    _check_index("rotation r", k, ROTATION_STEPS)
    if piece.piece_type == chess.KING:
        return KING_YAW_DEG[k]
    if piece.piece_type == chess.KNIGHT:
        return KNIGHT_YAW_DEG[k]
    return 0.0


def image_name(c: int, r: int, k: int) -> str:
    """Return the photo name ``img_C{c}_R{r}_r{k}.png``."""
    for label, value, count in (("column shift C", c, COLUMN_SHIFTS),
                                ("row shift R", r, ROW_SHIFTS), ("rotation r", k, ROTATION_STEPS)):
        _check_index(label, value, count)
    return f"img_C{c}_R{r}_r{k}.png"


def parse_image_name(name: str | PurePath) -> ImageId:
    """Read the indices from a photo name (a path is accepted; its folder is ignored).

    Raises:
        ImageNameError: Not ``img_C{0..7}_R{0..3}_r{0..4}.png``.
    """
    base = PurePath(name).name if isinstance(name, (str, PurePath)) else None
    match = _NAME.fullmatch(base) if base is not None else None
    if match is None:
        raise ImageNameError(f"not a piece-square photo name (img_C<c>_R<r>_r<k>.png): {name!r}")
    c, r, k = (int(g) for g in match.groups())
    if f"img_C{c}_R{r}_r{k}.png" != base:
        raise ImageNameError(f"indices with leading zeros in {name!r}")
    try:
        image_name(c, r, k)
    except ImageNameError as exc:
        raise ImageNameError(f"{name!r}: {exc}") from None
    return ImageId(c, r, k)


def label_for_image(name: str | PurePath) -> tuple[str, dict[chess.Square, float]]:
    """Return a photo's label: the placement FEN and the yaw (deg) of every occupied square."""
    c, r, k = parse_image_name(name)
    board = layout(c, r)
    return board.board_fen(), {s: rotation_deg(p, k) for s, p in board.piece_map().items()}


def all_image_names() -> list[str]:
    """Return the 160 photo names, ordered by C, then R, then r."""
    return [image_name(c, r, k) for c in range(COLUMN_SHIFTS) for r in range(ROW_SHIFTS)
            for k in range(ROTATION_STEPS)]


# ------------------------------------------------------------------------------------------
# Subsets
# ------------------------------------------------------------------------------------------
def _layouts() -> list[tuple[int, int]]:
    return [(c, r) for c in range(COLUMN_SHIFTS) for r in range(ROW_SHIFTS)]


def subset_d() -> list[SubImage]:
    """Subset D: all 64 squares of the 32 unrotated photos (2,048 sub-images)."""
    out = []
    for c, r in _layouts():
        board, name = layout(c, r), image_name(c, r, 0)
        out.extend(SubImage(name, s, board.piece_at(s)) for s in chess.SQUARES)
    return out


def subset_r() -> list[SubImage]:
    """Subset R: each king or knight in the photo it was just turned for (1,280 sub-images)."""
    out = []
    for c, r in _layouts():
        board = layout(c, r)
        for k in range(1, ROTATION_STEPS):
            name = image_name(c, r, k)
            for square, piece in sorted(board.piece_map().items()):
                yaw = rotation_deg(piece, k)
                if yaw != rotation_deg(piece, k - 1):
                    out.append(SubImage(name, square, piece, (0.0, 0.0), yaw))
    return out


def subset_s() -> list[SubImage]:
    """Subset S (test only): each D sub-image with each of four quarter-square shifts (8,192)."""
    return [SubImage(d.image_name, d.square, d.piece, shift) for d in subset_d()
            for shift in QUARTER_SHIFTS]


def d_coverage() -> dict[chess.Piece | None, frozenset[chess.Square]]:
    """Return, for each piece (None: empty), the squares on which subset D shows it."""
    cover: dict[chess.Piece | None, set[chess.Square]] = {}
    for sub in subset_d():
        cover.setdefault(sub.piece, set()).add(sub.square)
    return {piece: frozenset(squares) for piece, squares in cover.items()}


# ------------------------------------------------------------------------------------------
# Fine-tuning splits
# ------------------------------------------------------------------------------------------
def key_squares(kind: KeyGrid) -> frozenset[chess.Square]:
    """Return the key squares of a grid.

    ``"3x3"``: files a, e, h x ranks 1, 4, 8; ``"4x4"``: files a, d, e, h x ranks 1, 4, 5, 8.

    Raises:
        PieceSquareError: Another kind.
    """
    if kind not in _KEY_GRIDS:
        raise PieceSquareError(f"key-square grid must be one of {sorted(_KEY_GRIDS)}, got {kind!r}")
    files, ranks = _KEY_GRIDS[kind]
    return frozenset(chess.parse_square(f + r) for f in files for r in ranks)


def _rotated(train_set: TrainSet) -> list[SubImage]:
    if train_set == "d":
        return []
    if train_set == "d+r":
        return [s for s in subset_r() if s.yaw_deg % 90.0 == 0.0]
    if train_set == "d+rr":
        return subset_r()
    raise PieceSquareError(f"training set must be 'd', 'd+r' or 'd+rr', got {train_set!r}")


def training_pool(train_set: TrainSet) -> list[SubImage]:
    """Return all sub-images of a training set (every square): D, plus the chosen rotations."""
    return subset_d() + _rotated(train_set)


def _val_test(items: list[SubImage], seed: int, part: str) -> tuple[list[SubImage], list[SubImage]]:
    shuffled = list(items)
    random.Random(f"piece-square/{part}/{seed}").shuffle(shuffled)
    n_val = round(VAL_SHARE * len(shuffled))
    return shuffled[:n_val], shuffled[n_val:]


def finetune_split(kind: KeyGrid, train_set: TrainSet, seed: int = 0) -> Split:
    """Split a training set for fine-tuning.

    Args:
        kind: Key-square grid, ``"3x3"`` or ``"4x4"``.
        train_set: ``"d"``, ``"d+r"`` or ``"d+rr"`` (see the module docstring).
        seed: Seed of the validation/test shuffle (the result depends on nothing else).

    Returns:
        train: the set's sub-images on the key squares (in D, then rotation order); val and
        test: its sub-images on the other squares, 20:80 (rounded), the D part and the rotated
        part each cut separately.

    Raises:
        PieceSquareError: Unknown ``kind`` or ``train_set``.
    """
    keys = key_squares(kind)
    train: list[SubImage] = []
    val: list[SubImage] = []
    test: list[SubImage] = []
    for part, items in (("d", subset_d()), (train_set, _rotated(train_set))):
        train.extend(s for s in items if s.square in keys)
        v, t = _val_test([s for s in items if s.square not in keys], seed, part)
        val.extend(v)
        test.extend(t)
    return Split(train, val, test)
