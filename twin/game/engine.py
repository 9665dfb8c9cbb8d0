"""The chess engine: Stockfish (or any UCI engine) through python-chess's ``chess.engine``.

The real robot asks Stockfish 15 twice a turn (SPEC, "Engine and interaction"): a short
evaluation after the human's move, whose change of win probability decides the gesture, and the
search for its own move at depth 20. The simulated human asks a second engine at a set strength
(``UCI_LimitStrength`` / ``UCI_Elo``). Everything that can go wrong with an engine binary (not
found, not executable, not a UCI engine, dying mid-game) becomes one :class:`EngineError` line,
so ``twin play`` never shows a traceback for a broken install.

Scores are kept from White's point of view, so that two evaluations of a game compare directly
whichever side moved; :meth:`Evaluation.win_probability` turns them to one side's percentage.
"""

from __future__ import annotations

import concurrent.futures
import math
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import chess
import chess.engine

from twin import config
from twin.game.errors import EngineError

#: Where Debian and a source install put Stockfish, looked at after PATH. Debian's package
#: installs it into the games directory, which is not on a normal user's PATH.
FALLBACK_PATHS = (Path("/usr/games/stockfish"), Path("/usr/local/bin/stockfish"))
#: Seconds a binary has to answer the UCI handshake before it is declared no UCI engine.
START_TIMEOUT_S = 10.0

#: What python-chess raises when an engine process misbehaves: ``TimeoutError`` when it does
#: not answer, ``CancelledError`` when it is killed while SimpleEngine waits on it.
_ENGINE_FAILURES = (chess.engine.EngineError, chess.engine.EngineTerminatedError, TimeoutError,
                    OSError, concurrent.futures.CancelledError)


def find_engine(path: str | os.PathLike | None = None) -> Path:
    """Return the engine binary to run: ``path`` if given, else Stockfish on PATH or in the
    usual install places.

    Raises:
        EngineError: ``path`` is missing or not executable, or no Stockfish is found.
    """
    if path is not None:
        given = Path(path).expanduser()
        if not given.is_file():
            raise EngineError(f"no engine at {given}: pass --engine with the path of a UCI "
                              "engine binary such as stockfish")
        if not os.access(given, os.X_OK):
            raise EngineError(f"the engine {given} is not executable (chmod +x it)")
        return given
    on_path = shutil.which("stockfish")
    if on_path:
        return Path(on_path)
    for candidate in FALLBACK_PATHS:
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return candidate
    searched = ", ".join(str(p) for p in FALLBACK_PATHS)
    raise EngineError(f"no chess engine found (stockfish on PATH, {searched}): install one with "
                      "'apt-get install stockfish' or pass --engine PATH")


def win_probability(cp: float) -> float:
    """The SPEC's win probability (percent) of a centipawn score: 100 / (1 + exp(-k cp))."""
    x = -config.WIN_PROBABILITY_SLOPE * cp
    if x > 700:  # exp would overflow; the probability is 0 to double precision
        return 0.0
    return 100.0 / (1.0 + math.exp(x))


@dataclass(frozen=True)
class Evaluation:
    """An engine's verdict on a position, from White's point of view.

    Attributes:
        cp: Centipawns for White, or None for a mate score.
        mate: Moves to mate (positive: White mates, negative: Black mates), or None.
        pv: The engine's principal variation from the position.
        depth: Search depth reached.
        seconds: Wall time of the search.
    """

    cp: int | None
    mate: int | None
    pv: tuple[chess.Move, ...]
    depth: int
    seconds: float

    def win_probability(self, color: chess.Color) -> float | None:
        """Percent chance of ``color`` winning by the SPEC's formula; None for a mate score."""
        if self.cp is None:
            return None
        return win_probability(self.cp if color == chess.WHITE else -self.cp)

    def as_dict(self) -> dict:
        """The evaluation as JSON-ready values (moves as UCI strings)."""
        return {"cp": self.cp, "mate": self.mate, "pv": [m.uci() for m in self.pv],
                "depth": self.depth, "seconds": self.seconds}


def _limit(depth: int | None, time_s: float | None, default_depth: int) -> chess.engine.Limit:
    if depth is not None and time_s is not None:
        raise EngineError("give the engine a depth or a time, not both")
    if time_s is not None:
        if time_s <= 0:
            raise EngineError(f"engine time must be positive, got {time_s} s")
        return chess.engine.Limit(time=time_s)
    depth = default_depth if depth is None else depth
    if depth < 1:
        raise EngineError(f"engine depth must be at least 1, got {depth}")
    return chess.engine.Limit(depth=depth)


def _evaluation(info: dict, seconds: float, path: Path,
                pv: tuple[chess.Move, ...] | None = None) -> Evaluation:
    score = info.get("score")
    if score is None:
        raise EngineError(f"the engine {path} sent no score for its search")
    white = score.white()
    return Evaluation(cp=white.score(), mate=white.mate(),
                      pv=tuple(info.get("pv", ())) if pv is None else pv,
                      depth=int(info.get("depth", 0)), seconds=seconds)


class Engine:
    """One running UCI engine; use it as a context manager or call :meth:`close`.

    Args:
        path: The engine binary (see :func:`find_engine`).
        threads: Search threads (SPEC: 10 on the real robot; ``config.ENGINE_THREADS`` here).
        hash_mb: Transposition table size.
        elo: Play at this strength (``UCI_LimitStrength``), clamped to the engine's range; the
            simulated human. None plays at full strength.
    """

    def __init__(self, path: str | os.PathLike, threads: int = config.ENGINE_THREADS,
                 hash_mb: int = config.ENGINE_HASH_MB, elo: int | None = None):
        self.path = Path(path)
        self.elo: int | None = None
        try:
            self._engine = chess.engine.SimpleEngine.popen_uci(str(self.path),
                                                               timeout=START_TIMEOUT_S)
        except _ENGINE_FAILURES as error:
            raise EngineError(f"the engine {self.path} did not start as a UCI engine "
                              f"({type(error).__name__}: {error})") from None
        try:
            self._configure(threads, hash_mb, elo)
        except BaseException:
            self.close()
            raise

    def _configure(self, threads: int, hash_mb: int, elo: int | None) -> None:
        options = self._engine.options
        wanted: dict[str, int | bool] = {}
        if "Threads" in options:
            wanted["Threads"] = threads
        if "Hash" in options:
            wanted["Hash"] = hash_mb
        if elo is not None:
            if "UCI_LimitStrength" not in options or "UCI_Elo" not in options:
                raise EngineError(f"the engine {self.path} cannot play at a set strength "
                                  "(no UCI_LimitStrength / UCI_Elo option)")
            option = options["UCI_Elo"]
            low = option.min if option.min is not None else elo
            high = option.max if option.max is not None else elo
            self.elo = int(min(max(elo, low), high))
            wanted["UCI_LimitStrength"] = True
            wanted["UCI_Elo"] = self.elo
        try:
            self._engine.configure(wanted)
        except _ENGINE_FAILURES as error:
            raise EngineError(f"the engine {self.path} refused its options {wanted}: "
                              f"{error}") from None

    @property
    def options(self) -> dict:
        """The engine's UCI options as python-chess reads them (name -> ``Option``)."""
        return dict(self._engine.options)

    @property
    def config(self) -> dict:
        """The option values the engine was last set to (name -> value)."""
        return dict(self._engine.protocol.config)

    def evaluate(self, board: chess.Board, depth: int | None = None,
                 time_s: float | None = None) -> Evaluation:
        """Evaluate ``board`` to ``depth`` (default ``config.EVALUATION_DEPTH``) or for
        ``time_s`` seconds."""
        limit = _limit(depth, time_s, config.EVALUATION_DEPTH)
        engine = self._running()
        start = time.perf_counter()
        try:
            info = engine.analyse(board, limit)
        except _ENGINE_FAILURES as error:
            raise self._died(error) from None
        return _evaluation(info, time.perf_counter() - start, self.path)

    def best_move(self, board: chess.Board, depth: int | None = None,
                  time_s: float | None = None) -> tuple[chess.Move, Evaluation]:
        """The engine's move in ``board`` (default depth ``config.ENGINE_DEPTH``) and its
        evaluation of the position before the move, its line starting with that move.

        At a set strength the engine may play another move than its line's first; the line is
        then just that move, and the score is still that of its best line.
        """
        if board.is_game_over():
            raise EngineError(f"no move to search: the game is over ({board.result()})")
        limit = _limit(depth, time_s, config.ENGINE_DEPTH)
        engine = self._running()
        start = time.perf_counter()
        try:
            result = engine.play(board, limit, info=chess.engine.INFO_ALL)
        except _ENGINE_FAILURES as error:
            raise self._died(error) from None
        seconds = time.perf_counter() - start
        if result.move is None:
            raise EngineError(f"the engine {self.path} returned no move for {board.fen()}")
        pv = tuple(result.info.get("pv", ()))
        if not pv or pv[0] != result.move:
            pv = (result.move,)
        return result.move, _evaluation(result.info, seconds, self.path, pv)

    def _running(self) -> chess.engine.SimpleEngine:
        if self._engine is None:
            raise EngineError(f"the engine {self.path} was closed")
        return self._engine

    def _died(self, error: BaseException) -> EngineError:
        return EngineError(f"the engine {self.path} failed mid-game "
                           f"({type(error).__name__}: {error})")

    def close(self) -> None:
        """Stop the engine process; safe to call twice or after the engine died."""
        engine = getattr(self, "_engine", None)
        if engine is None:
            return
        self._engine = None
        try:
            engine.quit()
        except _ENGINE_FAILURES:
            engine.close()

    def __enter__(self) -> Engine:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
