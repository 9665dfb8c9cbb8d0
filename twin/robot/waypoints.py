"""The Cartesian waypoints of each primitive step: where the TCP goes, and when the gripper acts.

Pure geometry (no MuJoCo): a :class:`twin.core.plan.Step` becomes a *chain*, a list of
:class:`Line` (a straight TCP segment, hand pointing down) and :class:`Grip` (open or close)
items, in order. The heights are those of :mod:`twin.core.grasp_geometry` (TCP above the surface
the piece stands on), the squares those of :mod:`twin.board_geometry`:

* ``slide``: descend over the source, close, slide to the target at the slide height, set the
  piece down to the release height, open, lift.
* ``hop``: descend, close, lift to the carry height, carry over the target, lower to the release
  height, open, lift.
* ``remove``: descend, close, lift, carry over the capture box, open (the piece drops into it).
* ``place_reserve``: descend over the reserve piece, close, lift to the carry height (over the
  board), carry over the target, lower, open, lift.

The carry height is the approach height over the board (a reserve piece stands lower, on the
table, but is carried over the board's pieces).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import chess
import numpy as np

from twin import config
from twin.board_geometry import square_centre_world
from twin.core import grasp_geometry
from twin.core.plan import Step

#: Drop points in the capture box, relative to its centre (m): captured pieces are spread out.
BOX_DROP_OFFSETS = tuple((dx, dy) for dy in (-0.05, 0.0, 0.05) for dx in (-0.035, 0.035))


@dataclass(frozen=True)
class Line:
    """A straight TCP segment.

    Attributes:
        start: World start (m).
        end: World end (m).
        label: What the segment does (``descend``, ``slide``, ``lift``, ``carry``, ``lower``).
        holding: Whether the gripper holds the step's piece on this segment.
    """

    start: np.ndarray
    end: np.ndarray
    label: str
    holding: bool


@dataclass(frozen=True)
class Grip:
    """A gripper action: ``close`` on the step's piece or ``open``."""

    action: Literal["close", "open"]


Item = Line | Grip


@dataclass(frozen=True)
class Chain:
    """The items of one step, and what it handles.

    Attributes:
        step: The step.
        items: Lines and grips in order.
        piece_name: Name of the placement handled (the body ``piece_<name>``).
        kind: The way it is carried out (a slide may be turned into a hop, see the planner).
    """

    step: Step
    items: tuple[Item, ...]
    piece_name: str
    kind: str = field(default="")

    @property
    def start(self) -> np.ndarray:
        """The TCP's first point."""
        return next(i for i in self.items if isinstance(i, Line)).start

    @property
    def end(self) -> np.ndarray:
        """The TCP's last point."""
        return [i for i in self.items if isinstance(i, Line)][-1].end


def _at(xy: np.ndarray, z: float) -> np.ndarray:
    return np.array([float(xy[0]), float(xy[1]), float(z)])


def square_xy(square: chess.Square, pose: config.BoardPose) -> np.ndarray:
    """Return the world (x, y) of a square's centre."""
    return square_centre_world(square, pose)[:2]


def box_drop_xy(index: int) -> np.ndarray:
    """Return the world (x, y) where the ``index``-th captured piece is dropped."""
    dx, dy = BOX_DROP_OFFSETS[index % len(BOX_DROP_OFFSETS)]
    return np.array([config.CAPTURE_BOX_CENTRE[0] + dx, config.CAPTURE_BOX_CENTRE[1] + dy])


def _descend_and_close(xy: np.ndarray, surface: float, top: float, piece_type: int) -> list[Item]:
    grasp = _at(xy, surface + grasp_geometry.grasp_height(piece_type))
    return [Line(_at(xy, top), grasp, "descend", False), Grip("close")]


def slide_items(source_xy: np.ndarray, target_xy: np.ndarray, piece_type: int,
                surface: float) -> list[Item]:
    """Return the chain items of a slide on a surface (world z of the board's top)."""
    approach = surface + grasp_geometry.approach_height(piece_type)
    grasp = surface + grasp_geometry.grasp_height(piece_type)
    slide = surface + grasp_geometry.slide_height(piece_type)
    release = surface + grasp_geometry.release_height(piece_type)
    return [
        *_descend_and_close(source_xy, surface, approach, piece_type),
        Line(_at(source_xy, grasp), _at(target_xy, slide), "slide", True),
        Line(_at(target_xy, slide), _at(target_xy, release), "set", True),
        Grip("open"),
        Line(_at(target_xy, release), _at(target_xy, approach), "lift", False),
    ]


def hop_items(source_xy: np.ndarray, source_surface: float, target_xy: np.ndarray | None,
              target_surface: float, piece_type: int, carry: float,
              drop: bool = False) -> list[Item]:
    """Return the chain items of a carried move (hop, removal or reserve placement).

    Args:
        source_xy: World (x, y) of the piece.
        source_surface: World z of the surface it stands on.
        target_xy: World (x, y) where it goes.
        target_surface: World z of the surface it goes to (ignored when dropping).
        piece_type: Its type.
        carry: World z of the TCP while carrying.
        drop: Release at the carry height (into the capture box) instead of setting it down.
    """
    grasp = source_surface + grasp_geometry.grasp_height(piece_type)
    items: list[Item] = [
        *_descend_and_close(source_xy, source_surface, carry, piece_type),
        Line(_at(source_xy, grasp), _at(source_xy, carry), "lift", True),
        Line(_at(source_xy, carry), _at(target_xy, carry), "carry", True),
    ]
    if drop:
        return items + [Grip("open")]
    release = target_surface + grasp_geometry.release_height(piece_type)
    return items + [
        Line(_at(target_xy, carry), _at(target_xy, release), "lower", True),
        Grip("open"),
        Line(_at(target_xy, release), _at(target_xy, carry), "lift", False),
    ]


def translate_items(items: tuple[Item, ...], offset: np.ndarray) -> tuple[Item, ...]:
    """Return chain items with every line moved by a world offset (m)."""
    offset = np.asarray(offset, dtype=float)
    return tuple(Line(i.start + offset, i.end + offset, i.label, i.holding)
                 if isinstance(i, Line) else i for i in items)


def step_chain(step: Step, piece_name: str, pose: config.BoardPose, *,
               source_xy: np.ndarray | None = None, captured_index: int = 0,
               as_hop: bool = False, offset: np.ndarray | None = None) -> Chain:
    """Return the chain of a planned step.

    Args:
        step: The step (:func:`twin.core.plan.plan_move`).
        piece_name: The placement name of the piece it handles.
        pose: The board's pose.
        source_xy: Where the piece stands (world x, y): required for a reserve piece; for a
            board piece, where the robot believes it stands (default: its square's centre,
            as the real robot assumes).
        captured_index: How many pieces are in the capture box already (spreads the drops).
        as_hop: Carry a slide's piece like a hop instead.
        offset: A world (3,) offset added to every point (the robot's compensation of its
            system error, and in simulation the arm's own positioning error).
    """
    chain = _step_chain(step, piece_name, pose, source_xy, captured_index, as_hop)
    if offset is None or not np.any(offset):
        return chain
    return Chain(chain.step, translate_items(chain.items, offset), chain.piece_name, chain.kind)


def _step_chain(step: Step, piece_name: str, pose: config.BoardPose,
                source_xy: np.ndarray | None, captured_index: int, as_hop: bool) -> Chain:
    piece_type = step.piece.piece_type
    board_z = pose.z
    carry = board_z + grasp_geometry.approach_height(piece_type)
    if step.kind == "place_reserve":
        if source_xy is None:
            raise ValueError("a reserve piece needs its position")
        items = hop_items(source_xy, 0.0, square_xy(step.target, pose), board_z, piece_type, carry)
        return Chain(step, tuple(items), piece_name, "place_reserve")
    src = square_xy(step.source, pose) if source_xy is None else np.asarray(source_xy)[:2]
    if step.kind == "remove":
        items = hop_items(src, board_z, box_drop_xy(captured_index), 0.0, piece_type, carry,
                          drop=True)
        return Chain(step, tuple(items), piece_name, "remove")
    tgt = square_xy(step.target, pose)
    if step.kind == "hop" or as_hop:
        items = hop_items(src, board_z, tgt, board_z, piece_type, carry)
        return Chain(step, tuple(items), piece_name, "hop")
    return Chain(step, tuple(slide_items(src, tgt, piece_type, board_z)), piece_name, "slide")
