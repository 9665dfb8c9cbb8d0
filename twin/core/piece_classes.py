"""The piece symbols in the orders the package uses, in one place.

Two orders exist on purpose, and each has one name:

* :data:`LABEL_SYMBOLS` (``P N B R Q K p n b r q k``, python-chess's piece-type order, white
  first): the codes of the data sets' stored labels. A square's label is the index of its
  piece's FEN symbol in this string (-1: empty). It is part of the data set format.
* :data:`PIECE_CLASSES` (``B K N P Q R b k n p q r``, the symbols sorted by code point): the
  output order of the twin's piece classifier.
* :data:`CHESSCOG_PIECE_CLASSES` (``b k n p q r B K N P Q R``): chesscog's classifier order
  (torchvision's ``ImageFolder`` sorts its class names ``black_bishop ... white_rook``).

And :data:`START_COUNTS`, how many pieces of each type a side starts with.
"""

from __future__ import annotations

import chess

#: Stored label codes of the data sets: index in this string (FEN symbols); -1 is empty.
LABEL_SYMBOLS = "PNBRQKpnbrqk"
#: The 12 piece classes of the twin's piece classifier, as FEN symbols (sorted: white first).
PIECE_CLASSES: tuple[str, ...] = ("B", "K", "N", "P", "Q", "R", "b", "k", "n", "p", "q", "r")
#: chesscog's order (sorted class names ``black_bishop`` ... ``white_rook``), as FEN symbols.
CHESSCOG_PIECE_CLASSES: tuple[str, ...] = ("b", "k", "n", "p", "q", "r",
                                           "B", "K", "N", "P", "Q", "R")
#: How many pieces of each type a side starts with (python-chess piece types).
START_COUNTS = {chess.PAWN: 8, chess.KNIGHT: 2, chess.BISHOP: 2, chess.ROOK: 2, chess.QUEEN: 1,
                chess.KING: 1}
