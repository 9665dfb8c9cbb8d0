"""Typed exceptions of the game: the chess engine, the loop, explanations."""

from twin.errors import TwinError


class GameError(TwinError, RuntimeError):
    """A game that cannot go on for a reason the user can fix (an input, a service, a file)."""


class EngineError(GameError):
    """A chess engine that is missing, does not start, is not a UCI engine, or died mid-game."""
