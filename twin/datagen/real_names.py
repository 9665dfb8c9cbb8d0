"""The photo names of a rendered real set: choosing some of them, and the game set's positions.

The piece-square set's names come from its protocol
(:func:`twin.core.piece_square_protocol.all_image_names`); the game set G names the start
position and the position after every ply of chosen games of a PGN file
``g{game}_p{ply:03d}.png`` (:func:`game_positions`; the games are read by
:func:`twin.core.pgn.read_games`).
:func:`select_names` reads the command line's ``--images`` (names and glob patterns).
"""

from __future__ import annotations

import fnmatch
import os
from collections.abc import Sequence

from twin.core.pgn import PgnError, read_games
from twin.datagen.errors import RealSetError
from twin.datagen.positions import fits_pool

__all__ = ["select_names", "game_image_name", "game_positions"]


def select_names(all_names: Sequence[str], spec: str | Sequence[str] | None) -> list[str]:
    """Select image names: a comma-separated list (or a sequence) of names and glob patterns.

    Returns the selected names in the order of ``all_names`` (all of them for None).

    Raises:
        RealSetError: A plain name that is not in ``all_names``, or nothing selected.
    """
    if spec is None:
        return list(all_names)
    tokens = [t.strip() for t in (spec.split(",") if isinstance(spec, str) else spec)]
    tokens = [t for t in tokens if t]
    chosen: set[str] = set()
    known = set(all_names)
    for token in tokens:
        if any(ch in token for ch in "*?["):
            matched = fnmatch.filter(all_names, token)
            if not matched:
                raise RealSetError(f"--images: pattern {token!r} matches no image of this set")
            chosen.update(matched)
        elif token in known:
            chosen.add(token)
        else:
            raise RealSetError(f"--images: {token!r} is not an image of this set "
                               f"(e.g. {all_names[0]!r})")
    if not chosen:
        raise RealSetError("--images selects no image")
    return [n for n in all_names if n in chosen]


def game_image_name(game: int, ply: int) -> str:
    """Return the photo name of a game-set position: ``g{game}_p{ply:03d}.png``."""
    return f"g{game}_p{ply:03d}.png"


def game_positions(pgn: str | os.PathLike, numbers: Sequence[int]) -> dict[str, str]:
    """Return image name -> FEN of every position of the chosen games (start and every ply).

    Raises:
        PgnError: See :func:`twin.core.pgn.read_games`; also a position the scene's piece pool
            cannot set up.
    """
    out: dict[str, str] = {}
    games = read_games(pgn, numbers)
    for n in [int(v) for v in dict.fromkeys(numbers)]:
        game = games[n]
        board = game.board()
        out[game_image_name(n, 0)] = board.fen()
        for ply, move in enumerate(game.mainline_moves(), start=1):
            board.push(move)
            out[game_image_name(n, ply)] = board.fen()
    for name, fen in out.items():
        if not fits_pool(fen):
            raise PgnError(f"{name}: position {fen} has more pieces of a type than the twin's "
                           "piece pool holds")
    return out
