"""Which piece body stands where: the bookkeeping of the scene's piece bodies over moves.

A scene's pieces are free bodies named after the square they started on (``piece_Pe2``) or their
reserve slot (``piece_reserve_Q0``). :class:`PieceRegistry` maps each square to the body on it,
keeps the unused reserve pieces and the captured ones, and is updated step by step as the robot
moves pieces, so a move's expected outcome can be compared with the simulator's truth.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import chess

from twin.core.plan import Step
from twin.errors import PlanError
from twin.scenes.builder import TwinScene


@dataclass
class PieceRegistry:
    """Placement names by square, in the reserve and in the capture box.

    Attributes:
        pieces: Placement name -> its piece.
        on_board: Square -> placement name of the body on it.
        reserve: Placement names of the unused reserve pieces, in order.
        captured: Placement names of the pieces in the capture box, in order.
    """

    pieces: dict[str, chess.Piece]
    on_board: dict[chess.Square, str]
    reserve: list[str] = field(default_factory=list)
    captured: list[str] = field(default_factory=list)

    @classmethod
    def from_scene(cls, scene: TwinScene) -> "PieceRegistry":
        """Return the registry of a freshly built scene."""
        pieces = {p.name: p.piece for p in scene.placements}
        on_board = {p.square: p.name for p in scene.placements if p.square is not None}
        reserve = [p.name for p in scene.placements if p.square is None]
        return cls(pieces, on_board, reserve)

    def copy(self) -> "PieceRegistry":
        """Return an independent copy."""
        return PieceRegistry(dict(self.pieces), dict(self.on_board), list(self.reserve),
                             list(self.captured))

    def reserve_piece(self, piece: chess.Piece) -> str:
        """Return the first unused reserve piece of a kind.

        Raises:
            PlanError: If the reserve has none left.
        """
        for name in self.reserve:
            if self.pieces[name] == piece:
                return name
        raise PlanError(f"no {chess.piece_name(piece.piece_type)} of that colour left in the reserve")

    def name_for(self, step: Step) -> str:
        """Return the placement name of the piece a step handles."""
        if step.kind == "place_reserve":
            return self.reserve_piece(step.piece)
        name = self.on_board.get(step.source)
        if name is None or self.pieces[name] != step.piece:
            raise PlanError(f"step {step}: the scene has no {step.piece.symbol()} on its source")
        return name

    def apply(self, step: Step, name: str) -> None:
        """Record that a step moved the piece ``name``."""
        if step.kind == "place_reserve":
            self.reserve.remove(name)
        else:
            del self.on_board[step.source]
        if step.target is None:
            self.captured.append(name)
        else:
            self.on_board[step.target] = name

    def piece_map(self) -> dict[chess.Square, chess.Piece]:
        """Return square -> piece of the bodies on the board."""
        return {sq: self.pieces[name] for sq, name in self.on_board.items()}
