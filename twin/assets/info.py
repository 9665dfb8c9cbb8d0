"""A summary of the generated assets, measured from what was generated (``twin assets info``)."""

from __future__ import annotations

import chess

from twin import board_geometry, config
from twin.assets import pieces


def assets_info() -> dict:
    """Return the board, marker and piece facts, the pieces measured from their meshes.

    Returns:
        A JSON-serialisable dict with keys ``board``, ``markers`` and ``pieces``.
    """
    piece_info = {}
    for piece_type in chess.PIECE_TYPES:
        mesh = pieces.piece_mesh(piece_type)
        height, base = pieces.measure_mesh(mesh)
        spec_height, spec_base = config.PIECE_DIMENSIONS[piece_type]
        piece_info[chess.piece_name(piece_type)] = {
            "height_m": round(float(height), 6),
            "base_width_m": round(float(base), 6),
            "spec_height_m": spec_height,
            "spec_base_width_m": spec_base,
            "faces": int(len(mesh.faces)),
            "watertight": bool(mesh.is_watertight),
        }
    return {
        "board": {
            "size_m": config.BOARD_SIZE,
            "square_m": config.SQUARE_SIZE,
            "border_m": config.BORDER,
            "thickness_m": config.BOARD_THICKNESS,
        },
        "markers": {
            "dictionary": config.ARUCO_DICT,
            "size_m": config.MARKER_SIZE,
            "ids": {corner: marker_id for corner, marker_id in config.MARKER_IDS.items()},
            "centres_board_m": {
                str(marker_id): [round(float(v), 6) for v in xy]
                for marker_id, xy in board_geometry.marker_centres_board().items()
            },
        },
        "pieces": piece_info,
    }
