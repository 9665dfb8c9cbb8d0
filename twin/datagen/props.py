"""What the generator adds to the scene: table and wall looks, a back wall, distractor objects.

:func:`add_props` is passed to :func:`twin.scenes.builder.build_scene` as ``extend``. It adds
one material per table look and per wall look (procedural textures, fixed seed), a wall behind
the table, and one body per distractor slot (:data:`twin.datagen.randomize.DISTRACTOR_KINDS`),
parked under the table, and a parked crease strip per fold line of the board
(:mod:`twin.datagen.folds`); with ``board_looks``, one material per other board print
(:data:`BOARD_LOOKS`, the wide domain's). Nothing here changes per image: :mod:`twin.datagen.apply` switches
materials, moves distractors and tints colours on the compiled model.
"""

from __future__ import annotations

import cv2
import mujoco
import numpy as np

from twin import config
from twin.assets.board import BoardColours, board_texture
from twin.assets.board import encode_png as encode_rgb_png
from twin.datagen.folds import CREASES, HALF_THICKNESS, LIFT, crease_name
from twin.datagen.randomize import DISTRACTOR_KINDS, TABLE_LOOKS, WALL_LOOKS
from twin.images import encode_png
from twin.scenes.builder import PARKED_GROUP, PIECE_GROUP, POOL_PARK_Z

#: Side of the procedural textures (px).
TEXTURE_PX = 512
#: The wall behind the table: distance of its face beyond the table's far edge (m).
WALL_GAP = 0.8
#: Other boards than the robot's (``printed``): colours, coordinates printed, markers printed.
BOARD_LOOKS = {
    "vinyl_green": (BoardColours(light=(238, 236, 222), dark=(62, 122, 78),
                                 border=(234, 232, 218), text=(40, 44, 40)), True, False),
    "vinyl_brown": (BoardColours(light=(242, 228, 196), dark=(128, 82, 50),
                                 border=(238, 226, 198), text=(60, 40, 30)), True, False),
    "wood_dark": (BoardColours(light=(206, 168, 118), dark=(92, 56, 32),
                               border=(70, 42, 26)), False, False),
    "grey_markers": (BoardColours(light=(228, 228, 226), dark=(92, 94, 98),
                                  border=(196, 196, 196), text=(30, 30, 30)), False, True),
}
#: Resolution of the other boards' textures (px per m; the robot's board has 4,000).
BOARD_LOOK_PX_PER_M = 3000.0
_KINDS = {"box": mujoco.mjtGeom.mjGEOM_BOX, "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
          "sphere": mujoco.mjtGeom.mjGEOM_SPHERE, "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE}


def table_material(look: str) -> str:
    """Return the material name of a table look."""
    return f"dg_table_{look}"


def wall_material(look: str) -> str:
    """Return the material name of a wall look."""
    return f"dg_wall_{look}"


def board_material(look: str) -> str:
    """Return the material name of a board look (``printed``: the robot's board)."""
    return "board" if look == "printed" else f"dg_board_{look}"


def distractor_name(slot: int) -> str:
    """Return the body (and geom) name of a distractor slot."""
    return f"dg_distractor{slot}"


def distractor_parking(slot: int) -> tuple[float, float, float]:
    """Return where a distractor slot is parked: under the table, beyond the piece pool."""
    return (-0.6 + 0.2 * slot, config.TABLE_CENTRE_Y - 0.4, POOL_PARK_Z + 0.1)


def _smooth_noise(rng: np.random.Generator, cells: int, size: int = TEXTURE_PX) -> np.ndarray:
    small = rng.standard_normal((cells, cells)).astype(np.float32)
    return cv2.resize(small, (size, size), interpolation=cv2.INTER_CUBIC)


def texture(look: str, seed: int = 0) -> np.ndarray:
    """Return a procedural grey texture (H, W, 3) uint8 near white, for a material to tint.

    Args:
        look: ``"wood"`` (warped grain), ``"speckle"`` (laminate flecks) or ``"fabric"`` (weave).
        seed: Seed of the pattern.
    """
    rng = np.random.default_rng([seed, len(look)])
    n = TEXTURE_PX
    y, x = np.mgrid[0:n, 0:n].astype(np.float32) / n
    if look == "wood":
        warp = 0.012 * _smooth_noise(rng, 4) + 0.003 * _smooth_noise(rng, 16)
        grain = 0.5 + 0.5 * np.sin(2 * np.pi * 40 * (x + warp))
        planks = rng.uniform(-0.05, 0.05, 4)[np.minimum((x * 4).astype(int), 3)]
        value = 0.84 + 0.08 * grain ** 4 + planks + 0.02 * _smooth_noise(rng, 64)
    elif look == "speckle":
        value = 0.93 + 0.02 * _smooth_noise(rng, 16)
        flecks = rng.random((n, n)) < 0.02
        value = np.where(flecks, value - rng.uniform(0.1, 0.35, (n, n)), value)
    elif look == "fabric":
        weave = ((np.floor(x * n / 3) + np.floor(y * n / 3)) % 2).astype(np.float32)
        value = 0.86 + 0.06 * weave + 0.03 * rng.standard_normal((n, n)).astype(np.float32)
    else:
        raise ValueError(f"unknown texture look {look!r}")
    grey = (np.clip(value, 0.0, 1.0) * 255).astype(np.uint8)
    return np.repeat(grey[..., None], 3, axis=2)


def _add_looks(spec: mujoco.MjSpec) -> None:
    assets = dict(spec.assets)
    for prefix, looks, repeat in (("dg_table", TABLE_LOOKS, (3, 3)), ("dg_wall", WALL_LOOKS, (6, 3))):
        for look in looks:
            material = spec.add_material(name=f"{prefix}_{look}", rgba=[0.8, 0.8, 0.8, 1.0],
                                         specular=0.1, shininess=0.1, texrepeat=list(repeat))
            if look == "plain":
                continue
            name = f"{prefix}_{look}"
            if f"dg_{look}.png" not in assets:
                assets[f"dg_{look}.png"] = encode_png(texture(look), compression=None)
            spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D, file=f"dg_{look}.png")
            material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
    spec.assets = assets


def _add_wall(spec: mujoco.MjSpec) -> None:
    y = config.TABLE_CENTRE_Y + config.TABLE_SIZE[1] / 2 + WALL_GAP
    spec.worldbody.add_geom(name="dg_wall", type=mujoco.mjtGeom.mjGEOM_BOX, size=[3.0, 0.02, 1.6],
                            pos=[0.0, y, 0.8], material=wall_material(WALL_LOOKS[0]),
                            contype=0, conaffinity=0)


def _add_distractors(spec: mujoco.MjSpec) -> None:
    for slot, kind in enumerate(DISTRACTOR_KINDS):
        body = spec.worldbody.add_body(name=distractor_name(slot), pos=list(distractor_parking(slot)))
        body.add_geom(name=distractor_name(slot), type=_KINDS[kind], size=[0.02, 0.02, 0.02],
                      rgba=[0.5, 0.5, 0.5, 1.0], contype=0, conaffinity=0, group=PARKED_GROUP)


def _add_board_looks(spec: mujoco.MjSpec, looks) -> None:
    assets = dict(spec.assets)
    for look in looks:
        if look == "printed":
            continue
        colours, coordinates, markers = BOARD_LOOKS[look]
        name = board_material(look)
        assets[f"{name}.png"] = encode_rgb_png(board_texture(
            BOARD_LOOK_PX_PER_M, colours, coordinates=coordinates, markers=markers))
        spec.add_texture(name=name, type=mujoco.mjtTexture.mjTEXTURE_2D, file=f"{name}.png")
        material = spec.add_material(name=name, specular=0.15, shininess=0.3)
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
    spec.assets = assets


def add_props(spec: mujoco.MjSpec, board_looks=("printed",)) -> None:
    """Add the generator's looks, wall and distractor slots to a scene spec, and draw the table
    top last; ``board_looks`` adds the materials of other boards (:data:`BOARD_LOOKS`)."""
    _add_board_looks(spec, board_looks)
    _add_looks(spec)
    _add_wall(spec)
    _add_distractors(spec)
    _add_folds(spec)
    _draw_table_last(spec)


def _add_folds(spec: mujoco.MjSpec) -> None:
    """One parked crease strip per fold line on the board's top face (:mod:`twin.datagen.folds`),
    each with its own unlit-looking material (no specular) whose colour the stage sets."""
    board = spec.body("board")
    if board is None:  # a spec without the board
        return
    half = config.BOARD_SIZE / 2
    for crease in CREASES:
        name = crease_name(crease)
        spec.add_material(name=name, rgba=[1.0, 1.0, 1.0, 0.3], specular=0.0, shininess=0.0)
        size = [half, 0.001, HALF_THICKNESS] if crease == "ranks" else [0.001, half, HALF_THICKNESS]
        board.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, size=size,
                       pos=[0.0, 0.0, config.BOARD_THICKNESS + LIFT + HALF_THICKNESS],
                       material=name, contype=0, conaffinity=0, group=PARKED_GROUP)


#: The body that carries the table top in the generator's scene (see :func:`_draw_table_last`).
TABLE_BODY = "dg_table"


def _draw_table_last(spec: mujoco.MjSpec) -> None:
    """Move the table top into a fixed body after all others, so that it is drawn last.

    MuJoCo draws geoms in model order, world geoms first, and culls nothing; drawn first, the
    table top is shaded over the whole image and then covered again by the board, the pieces and
    the arm. Drawn last, the depth test rejects its fragments wherever they stand in front of it
    (about half the image): the same pixels for less fill in every lit pass. The generator never
    steps physics, so the body order changes nothing else.
    """
    old = spec.geom("table")
    if old is None:  # a spec without the room
        return
    values = dict(type=old.type, size=list(old.size), pos=list(old.pos), quat=list(old.quat),
                  material=old.material, rgba=list(old.rgba), group=old.group,
                  contype=old.contype, conaffinity=old.conaffinity, friction=list(old.friction))
    spec.delete(old)
    spec.worldbody.add_body(name=TABLE_BODY).add_geom(name="table", **values)


#: Geom group of an active distractor (drawn like the pieces).
ACTIVE_GROUP = PIECE_GROUP
