"""Reading PGN files with python-chess: every game of a file, or chosen games by number.

One reader for the whole package: the synthetic generator samples positions from every game of
a file (:func:`iter_games`), the game set G renders chosen games (:func:`read_games`). A file is
read as UTF-8 (Latin-1 if it is not valid UTF-8); anything that is not a readable PGN file is a
:class:`PgnError` naming the file. Imports python-chess only.
"""

from __future__ import annotations

import io
import logging
import os
from collections.abc import Iterator, Sequence
from pathlib import Path

import chess
import chess.pgn

from twin.errors import TwinError

__all__ = ["PgnError", "iter_games", "read_games"]


class PgnError(TwinError, ValueError):
    """A PGN file that is missing, unreadable or holds no game python-chess can parse."""


def iter_games(path: str | os.PathLike) -> Iterator[chess.pgn.Game]:
    """Yield every game of a PGN file, in file order (python-chess's ``read_game``).

    Raises:
        PgnError: A missing file, a folder, an unreadable file or binary data (on the first
            ``next``).
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="strict")
    except FileNotFoundError:
        raise PgnError(f"PGN file not found: {path}") from None
    except IsADirectoryError:
        raise PgnError(f"{path} is a folder, not a PGN file") from None
    except UnicodeDecodeError:
        try:
            text = path.read_text(encoding="latin-1")
        except OSError as exc:
            raise PgnError(f"cannot read {path}: {exc.strerror or exc}") from None
    except OSError as exc:
        raise PgnError(f"cannot read {path}: {exc.strerror or exc}") from None
    if "\x00" in text:
        raise PgnError(f"{path} is not a PGN file (binary data)")
    stream = io.StringIO(text)
    while True:
        game = chess.pgn.read_game(stream)
        if game is None:
            return
        yield game


def read_games(pgn: str | os.PathLike, numbers: Sequence[int]) -> dict[int, chess.pgn.Game]:
    """Read games of a PGN file by their 1-based numbers in file order.

    Raises:
        PgnError: A missing or unreadable file, a file without games, a game number out of
            range, or a chosen game python-chess cannot parse (illegal moves) or without moves.
    """
    path = Path(pgn)
    wanted = sorted(set(int(n) for n in numbers))
    if not wanted:
        raise PgnError("no game numbers given")
    if wanted[0] < 1:
        raise PgnError(f"game numbers are 1-based, got {wanted[0]}")
    found: dict[int, chess.pgn.Game] = {}
    count = 0
    pgn_log = logging.getLogger("chess.pgn")
    level = pgn_log.level
    pgn_log.setLevel(logging.CRITICAL)  # python-chess logs every illegal move; we raise instead
    try:
        for count, game in enumerate(iter_games(path), start=1):
            if count in wanted:
                found[count] = game
            if count >= wanted[-1]:
                break
    finally:
        pgn_log.setLevel(level)
    if count == 0:
        raise PgnError(f"{path} holds no game that python-chess can parse")
    missing = [n for n in wanted if n not in found]
    if missing:
        raise PgnError(f"{path} holds {count} games; no game number {missing[0]}")
    for n, game in found.items():
        if game.errors:
            raise PgnError(f"{path}, game {n}: python-chess cannot parse it: {game.errors[0]}")
        if game.next() is None:
            raise PgnError(f"{path}, game {n} has no moves (is the file a PGN file?)")
    return found
