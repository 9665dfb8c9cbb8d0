"""Posing a piece-pool scene: one compiled scene renders any position without a rebuild.

A scene built with ``SceneConfig(pool=True)`` (:mod:`twin.scenes.builder`) holds spare pieces
of every type parked under the table (:func:`~twin.scenes.builder.pool_parking`).
:func:`pose_pool` puts them on the board for a position by setting their free joints, and parks
and hides the others.
"""

from __future__ import annotations

import chess
import mujoco

from twin import config
from twin.errors import InvalidFenError
from twin.scenes import placement as placement_mod
from twin.scenes.builder import (PARKED_GROUP, PIECE_GROUP, POOL_COUNTS, POOL_PARK_Z, TwinScene,
                                 piece_body_name, pool_parking, set_piece_pose)
from twin.scenes.placement import Placement


def pose_pool(scene: TwinScene, position: chess.Board | str,
              placements: list[Placement] | None = None,
              pose: config.BoardPose | None = None) -> list[Placement]:
    """Put a pool scene's pieces on the board for a position and park the others.

    Sets the pool pieces' free joints (and hides the parked ones' visual geoms in
    :data:`PARKED_GROUP`), then runs ``mj_forward``: the scene is ready to render, no physics
    step needed. Updates ``scene.board`` and ``scene.placements``.

    Args:
        scene: A scene built with ``SceneConfig(pool=True)``.
        position: The position (a board, a FEN or ``"startpos"``).
        placements: Where its pieces stand, from :func:`twin.scenes.placement.place_pieces`
            (with the caller's offsets and yaws); default: every piece on its square centre.
            Placements without a square stand on the table top (e.g. captured pieces beside
            the board).
        pose: The board pose the placements were computed for (default: the scene's).

    Returns:
        The pieces posed, named after their pool bodies (``"pool_N1"``), with their squares
        (None for those on the table), in the order of ``placements``.

    Raises:
        InvalidFenError: For a FEN python-chess rejects, or a position with more pieces of a
            type than the pool holds.
        ValueError: For a scene that is not a pool scene.
    """
    if not scene.config.pool:
        raise ValueError("pose_pool needs a scene built with SceneConfig(pool=True)")
    board = placement_mod.parse_fen(position) if isinstance(position, str) else position
    pose = pose or scene.config.board_pose
    if placements is None:
        placements = placement_mod.place_pieces(board, pose)
    free: dict[str, list[Placement]] = {}
    for place in pool_parking():
        free.setdefault(place.piece.symbol(), []).append(place)
    model, data = scene.model, scene.data
    posed = []
    for place in placements:
        spares = free.get(place.piece.symbol(), [])
        if not spares:
            count = sum(p.piece == place.piece for p in placements)
            raise InvalidFenError(
                f"the position has {count} {chess.COLOR_NAMES[place.piece.color]} "
                f"{chess.piece_name(place.piece.piece_type)}s; the piece pool holds "
                f"{POOL_COUNTS[place.piece.piece_type]}")
        body = spares.pop(0)
        z = pose.z if place.square is not None else 0.0  # no square: on the table beside it
        _set_pool_piece(model, data, body.name, (*place.xy, z), place.yaw, PIECE_GROUP)
        posed.append(Placement(body.name, place.piece, place.square, place.xy, place.yaw,
                               place.offset))
    for spares in free.values():
        for body in spares:
            _set_pool_piece(model, data, body.name, (*body.xy, POOL_PARK_Z), 0.0, PARKED_GROUP)
    mujoco.mj_forward(model, data)
    scene.board = board
    scene.placements = posed
    return posed


def _set_pool_piece(model: mujoco.MjModel, data: mujoco.MjData, name: str,
                    xyz: tuple[float, float, float], yaw: float, group: int) -> None:
    set_piece_pose(data, name, xyz, yaw)
    model.geom(f"{piece_body_name(name)}_visual").group[0] = group
