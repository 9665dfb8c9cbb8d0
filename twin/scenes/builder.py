"""The table scene, composed with MuJoCo's MjSpec, from the board up to the robot.

Read :func:`build_spec` top to bottom: options and rendering settings, the room and table, the
board with its printed texture, the capture box, the pieces of the position (free bodies), the
reserve pieces, lights, the Panda with its printed fingers and hand camera, and the named fixed
cameras. :class:`TwinScene` holds the compiled model and data with the names a caller needs.

A *piece pool* scene (``SceneConfig(pool=True)``) holds, instead of one position's pieces, spare
pieces of every type parked under the table; :func:`twin.scenes.pool.pose_pool` puts them on the
board for any position by setting their free joints, so that one compiled scene renders many
positions (synthetic data) without a rebuild. :mod:`twin.scenes.export` writes a scene as MJCF.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field

import chess
import mujoco
import numpy as np

from twin import config
from twin.assets import board as board_asset
from twin.assets import gripper
from twin.assets import pieces as piece_assets
from twin.assets import robot
from twin.core.piece_collision import piece_collision
from twin.core.transforms import look_at_mujoco, quat_z
from twin.kinematics import views
from twin.scenes import placement as placement_mod
from twin.scenes.placement import Placement

#: Prefix of the Panda's names in the scene.
PANDA_PREFIX = "panda/"
#: Physics step (s).
TIMESTEP = 0.002
#: Largest off-screen image the scene renders by default (the ZED2's HD1080).
DEFAULT_OFFSCREEN = (config.CAMERA_WIDTH, config.CAMERA_HEIGHT)
#: Geom group of collision-only geoms (hidden in renders).
COLLISION_GROUP = 3
#: Board wood colour of its sides (RGBA).
BOARD_SIDE_RGBA = (0.38, 0.24, 0.14, 1.0)
#: Geom group of the pieces' visual geoms.
PIECE_GROUP = 2
#: Geom group of the room below the table top: the floor and the table legs. Everything in it
#: lies wholly below the table top, so a view whose image the table top fills cannot show any of
#: it; :class:`twin.scenes.render.SceneRenderer` then leaves the group out (it is drawn in every
#: other view, and by any renderer with MuJoCo's default groups 0-2).
UNDER_TABLE_GROUP = 1
#: Pieces of each type per colour in a piece pool: enough for every position without a third
#: queen or a fourth rook, knight or bishop of one colour.
POOL_COUNTS = {chess.PAWN: 8, chess.KNIGHT: 3, chess.BISHOP: 3, chess.ROOK: 3, chess.QUEEN: 2,
               chess.KING: 1}
#: Geom group of a parked pool piece's visual geom: hidden, so that it costs nothing to draw.
PARKED_GROUP = 4
#: Where pool pieces are parked: a grid under the table, just above the floor (world, m).
POOL_PARK_Z = -0.70
POOL_PARK_SPACING = 0.06
#: Thickness of the capture box's floor and walls (m): a piece set into the box stands on it.
CAPTURE_BOX_WALL = 0.005


@dataclass
class SceneConfig:
    """What to build.

    Attributes:
        fen: The position (FEN or ``"startpos"``).
        board_pose: Where the board lies on the table.
        seed: Seed of the piece jitter (None: every piece exactly on its square centre).
        max_offset: Largest random in-square offset per axis (m) when ``seed`` is given.
        max_yaw: Largest random extra yaw of each piece (rad) when ``seed`` is given.
        offsets: Explicit per-square offsets (board frame, m); win over the jitter.
        yaws: Explicit per-square extra yaws (rad); win over the jitter.
        arm_pose: A robot view name (``"ready"``, ``"hover"``, ...) or 7 joint angles.
        panda_path: A Panda model directory given by the user.
        offscreen: Largest (width, height) the scene will render.
        reserve: Whether to put spare pieces for promotions beside the board.
        pool: Build a piece pool (:data:`POOL_COUNTS` per colour, parked under the table)
            instead of the position's pieces; the position is then posed with :func:`pose_pool`.
    """

    fen: str = chess.STARTING_FEN
    board_pose: config.BoardPose = field(default_factory=config.BoardPose)
    seed: int | None = None
    max_offset: float = 0.003
    max_yaw: float = math.radians(30)
    offsets: dict[chess.Square, tuple[float, float]] | None = None
    yaws: dict[chess.Square, float] | None = None
    arm_pose: str | tuple[float, ...] = "ready"
    panda_path: str | os.PathLike | None = None
    offscreen: tuple[int, int] = DEFAULT_OFFSCREEN
    reserve: bool = True
    pool: bool = False


@dataclass
class TwinScene:
    """A compiled scene and the names of what is in it.

    Attributes:
        spec: The MjSpec it was compiled from.
        model: The compiled model.
        data: Its data, at the initial state.
        board: The position on the board.
        placements: Every piece put in the scene (board pieces, then reserve pieces); in a pool
            scene, the pool pieces on the board (parked ones are not listed), then the reserve.
        config: The configuration it was built from.
    """

    spec: mujoco.MjSpec
    model: mujoco.MjModel
    data: mujoco.MjData
    board: chess.Board
    placements: list[Placement]
    config: SceneConfig

    def piece_body(self, name: str) -> str:
        """Return the body name of a placed piece."""
        return piece_body_name(name)

    def piece_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """Return the current world (position, rotation matrix) of a placed piece's body."""
        body = self.data.body(piece_body_name(name))
        return body.xpos.copy(), body.xmat.reshape(3, 3).copy()

    def arm_qpos(self) -> np.ndarray:
        """Return the 7 arm joint angles."""
        return np.array([self.data.joint(PANDA_PREFIX + j).qpos[0] for j in robot.ARM_JOINTS])


def piece_body_name(name: str) -> str:
    """Return the body name of a placement's piece."""
    return f"piece_{name}"


def set_piece_pose(data: mujoco.MjData, name: str, xyz, yaw: float) -> None:
    """Put a placement's piece at a world position, upright, turned by ``yaw`` about z and at
    rest (its free joint's position, orientation and velocity); ``mj_forward`` is the caller's,
    once for all the pieces it moves."""
    joint = data.joint(f"{piece_body_name(name)}_free")
    joint.qpos[:3] = xyz
    joint.qpos[3:7] = quat_z(yaw)
    joint.qvel[:] = 0.0


def _stl_bytes(mesh) -> bytes:
    buf = io.BytesIO()
    mesh.export(buf, file_type="stl")
    return buf.getvalue()


def _add_options(spec: mujoco.MjSpec, cfg: SceneConfig) -> None:
    spec.modelname = "chess_twin"
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.visual.global_.offwidth = int(cfg.offscreen[0])
    spec.visual.global_.offheight = int(cfg.offscreen[1])
    spec.visual.quality.shadowsize = 2048  # 4096 doubles the cost of a software-rendered frame
    spec.visual.headlight.ambient = [0.15, 0.15, 0.15]
    spec.visual.headlight.diffuse = [0.15, 0.15, 0.15]
    spec.visual.headlight.specular = [0.05, 0.05, 0.05]
    spec.stat.center = [0.0, 0.35, 0.2]
    spec.stat.extent = 1.0


def _add_room_and_table(spec: mujoco.MjSpec) -> None:
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.72, 0.74, 0.76], rgb2=[0.38, 0.40, 0.42], width=256, height=256)
    spec.add_texture(name="floor", type=mujoco.mjtTexture.mjTEXTURE_2D,
                     builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.42, 0.42, 0.44],
                     rgb2=[0.38, 0.38, 0.40], width=512, height=512)
    floor = spec.add_material(name="floor", texrepeat=[8, 8])  # no reflectance: an extra pass
    floor.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor"
    spec.add_material(name="table", rgba=[0.62, 0.60, 0.56, 1.0], specular=0.1, shininess=0.1)
    world = spec.worldbody
    table_height = 0.75
    world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[4, 4, 0.1],
                   pos=[0, 0, -table_height], material="floor", group=UNDER_TABLE_GROUP)
    sx, sy = config.TABLE_SIZE
    world.add_geom(name="table", type=mujoco.mjtGeom.mjGEOM_BOX,
                   size=[sx / 2, sy / 2, 0.02], pos=[0, config.TABLE_CENTRE_Y, -0.02],
                   material="table")
    for i, (lx, ly) in enumerate([(-1, -1), (1, -1), (1, 1), (-1, 1)]):
        world.add_geom(name=f"table_leg{i}", type=mujoco.mjtGeom.mjGEOM_BOX,
                       size=[0.03, 0.03, (table_height - 0.04) / 2],
                       pos=[lx * (sx / 2 - 0.06), config.TABLE_CENTRE_Y + ly * (sy / 2 - 0.06),
                            -0.04 - (table_height - 0.04) / 2],
                       material="table", group=UNDER_TABLE_GROUP)


def _add_board(spec: mujoco.MjSpec, pose: config.BoardPose) -> None:
    spec.assets = {**spec.assets, "board.png": board_asset.encode_png(board_asset.board_texture())}
    spec.add_texture(name="board", type=mujoco.mjtTexture.mjTEXTURE_2D, file="board.png")
    mat = spec.add_material(name="board", specular=0.15, shininess=0.3)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "board"
    body = spec.worldbody.add_body(name="board", pos=[pose.x, pose.y, 0.0], quat=quat_z(pose.yaw))
    half = config.BOARD_SIZE / 2
    body.add_geom(name="board", type=mujoco.mjtGeom.mjGEOM_BOX,
                  size=[half, half, pose.z / 2], pos=[0, 0, pose.z / 2], material="board",
                  friction=[0.5, 0.005, 0.0001])
    body.add_site(name="board_centre", pos=[0, 0, pose.z], size=[0.002] * 3, group=5)


def _add_capture_box(spec: mujoco.MjSpec) -> None:
    sx, sy, sz = config.CAPTURE_BOX_SIZE
    wall = CAPTURE_BOX_WALL
    spec.add_material(name="capture_box", rgba=[0.30, 0.32, 0.36, 1.0], specular=0.2)
    body = spec.worldbody.add_body(name="capture_box", pos=[*config.CAPTURE_BOX_CENTRE, 0.0])
    body.add_geom(name="capture_box_floor", type=mujoco.mjtGeom.mjGEOM_BOX,
                  size=[sx / 2, sy / 2, wall / 2], pos=[0, 0, wall / 2], material="capture_box")
    for name, size, pos in [
        ("near", [sx / 2, wall / 2, sz / 2], [0, -sy / 2 + wall / 2, sz / 2]),
        ("far", [sx / 2, wall / 2, sz / 2], [0, sy / 2 - wall / 2, sz / 2]),
        ("left", [wall / 2, sy / 2, sz / 2], [-sx / 2 + wall / 2, 0, sz / 2]),
        ("right", [wall / 2, sy / 2, sz / 2], [sx / 2 - wall / 2, 0, sz / 2]),
    ]:
        body.add_geom(name=f"capture_box_{name}", type=mujoco.mjtGeom.mjGEOM_BOX, size=size,
                      pos=pos, material="capture_box")
    body.add_site(name="capture_drop", pos=[0, 0, sz + 0.05], size=[0.004] * 3, group=5)


def _add_piece_assets(spec: mujoco.MjSpec) -> None:
    assets = dict(spec.assets)
    for piece_type in chess.PIECE_TYPES:
        name = chess.piece_name(piece_type)
        assets[f"{name}.stl"] = _stl_bytes(piece_assets.piece_mesh(piece_type))
        spec.add_mesh(name=name, file=f"{name}.stl")
    spec.assets = assets
    for color, material in piece_assets.PIECE_MATERIALS.items():
        spec.add_material(name=f"piece_{chess.COLOR_NAMES[color]}", rgba=list(material.rgba),
                          specular=material.specular, shininess=material.shininess,
                          reflectance=material.reflectance)


def _add_piece(spec: mujoco.MjSpec, place: Placement, z: float) -> None:
    body = spec.worldbody.add_body(name=piece_body_name(place.name),
                                   pos=[place.xy[0], place.xy[1], z], quat=quat_z(place.yaw))
    body.add_freejoint(name=f"{piece_body_name(place.name)}_free")
    material = f"piece_{chess.COLOR_NAMES[place.piece.color]}"
    body.add_geom(name=f"{piece_body_name(place.name)}_visual", type=mujoco.mjtGeom.mjGEOM_MESH,
                  meshname=chess.piece_name(place.piece.piece_type), material=material,
                  contype=0, conaffinity=0, group=PIECE_GROUP, density=0.0)
    kinds = {
        "cylinder": mujoco.mjtGeom.mjGEOM_CYLINDER,
        "box": mujoco.mjtGeom.mjGEOM_BOX,
        "sphere": mujoco.mjtGeom.mjGEOM_SPHERE,
        "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
    }
    for i, prim in enumerate(piece_collision(place.piece.piece_type)):
        body.add_geom(name=f"{piece_body_name(place.name)}_col{i}", type=kinds[prim.kind],
                      size=list(prim.size), pos=list(prim.pos), group=COLLISION_GROUP,
                      density=config.PIECE_DENSITY, condim=4,
                      friction=[config.PIECE_FRICTION, 0.005, 0.0001], rgba=[0.8, 0.2, 0.2, 0.5])


def pool_parking() -> list[Placement]:
    """Return the pool's pieces at their parking places: rows under the table, White first."""
    pieces = [chess.Piece(piece_type, color) for color in (chess.WHITE, chess.BLACK)
              for piece_type, count in POOL_COUNTS.items() for _ in range(count)]
    per_row = int(config.TABLE_SIZE[0] / POOL_PARK_SPACING) - 2
    parked, index = [], {}
    for k, piece in enumerate(pieces):
        i = index[piece.symbol()] = index.get(piece.symbol(), -1) + 1
        row, col = divmod(k, per_row)
        xy = ((col - (per_row - 1) / 2) * POOL_PARK_SPACING,
              config.TABLE_CENTRE_Y + (row - 0.5) * POOL_PARK_SPACING)
        parked.append(Placement(f"pool_{piece.symbol()}{i}", piece, None, xy, 0.0))
    return parked


def _add_lights(spec: mujoco.MjSpec, pose: config.BoardPose) -> None:
    world = spec.worldbody
    world.add_light(name="key", pos=[0.5, -0.2, 1.6], dir=[-0.3, 0.55, -1.0], castshadow=True,
                    diffuse=[0.40, 0.40, 0.38], specular=[0.2, 0.2, 0.2], cutoff=60, exponent=2)
    world.add_light(name="fill", pos=[-0.8, 1.2, 1.4], dir=[0.5, -0.6, -1.0], castshadow=False,
                    diffuse=[0.18, 0.18, 0.20], specular=[0.05, 0.05, 0.05])
    world.add_light(name="ceiling", pos=[pose.x, pose.y, 2.2], dir=[0, 0, -1], castshadow=False,
                    diffuse=[0.15, 0.15, 0.15], specular=[0.0, 0.0, 0.0])


def _arm_qpos(cfg: SceneConfig) -> np.ndarray:
    if isinstance(cfg.arm_pose, str):
        return views.view_arm_qpos(cfg.arm_pose, cfg.panda_path)
    q = np.asarray(cfg.arm_pose, dtype=float)
    if q.shape != (7,):
        raise ValueError(f"arm_pose needs 7 joint angles, got {q.shape}")
    return q


def _add_robot(spec: mujoco.MjSpec, cfg: SceneConfig) -> None:
    panda = robot.panda_spec(cfg.panda_path)
    panda.option.integrator = spec.option.integrator
    frame = spec.worldbody.add_frame(pos=[0, 0, 0])
    frame.attach_body(panda.body("link0"), PANDA_PREFIX, "")


def _add_cameras(spec: mujoco.MjSpec, cfg: SceneConfig) -> None:
    world = spec.worldbody
    for view in views.ROBOT_VIEWS:
        T = views.hand_camera_pose(views.view_arm_qpos(view, cfg.panda_path), cfg.panda_path)
        quat = np.zeros(4)
        mujoco.mju_mat2Quat(quat, T[:3, :3].ravel())
        world.add_camera(name=view, pos=T[:3, 3], quat=quat, fovy=config.CAMERA_FOVY_DEG,
                         resolution=[config.CAMERA_WIDTH, config.CAMERA_HEIGHT])
    eye = np.array([0.55, 1.05, 0.62])
    target = np.array([0.0, 0.30, 0.10])
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, look_at_mujoco(eye, target).ravel())
    world.add_camera(name="overview", pos=eye, quat=quat, fovy=50)


def build_spec(cfg: SceneConfig) -> tuple[mujoco.MjSpec, chess.Board, list[Placement]]:
    """Compose the scene's MjSpec (not compiled).

    Returns:
        The spec, the parsed position and the placements of its pieces.

    Raises:
        twin.errors.InvalidFenError: For a FEN python-chess rejects.
        twin.errors.PandaModelNotFoundError: If the Panda model cannot be found.
    """
    position = placement_mod.parse_fen(cfg.fen)
    rng = np.random.default_rng(cfg.seed) if cfg.seed is not None else None
    placements = placement_mod.place_pieces(
        position, cfg.board_pose, offsets=cfg.offsets, yaws=cfg.yaws, rng=rng,
        max_offset=cfg.max_offset, max_yaw=cfg.max_yaw,
    )
    spec = mujoco.MjSpec()
    _add_options(spec, cfg)
    _add_room_and_table(spec)
    _add_board(spec, cfg.board_pose)
    _add_capture_box(spec)
    _add_piece_assets(spec)
    if cfg.pool:
        for place in pool_parking():
            _add_piece(spec, place, POOL_PARK_Z)
    else:
        for place in placements:
            _add_piece(spec, place, cfg.board_pose.z)
    if cfg.reserve:
        reserve = placement_mod.reserve_placements()
        for place in reserve:
            _add_piece(spec, place, 0.0)
        placements = placements + reserve
    _add_lights(spec, cfg.board_pose)
    _add_robot(spec, cfg)
    _add_cameras(spec, cfg)
    return spec, position, placements


def build_scene(cfg: SceneConfig | None = None, *,
                extend: Callable[[mujoco.MjSpec], None] | None = None, **kwargs) -> TwinScene:
    """Build and compile a scene, with the arm in ``cfg.arm_pose`` and the gripper open.

    Args:
        cfg: The configuration; keyword arguments build one (``build_scene(fen=...)``).
        extend: Called with the spec before it is compiled, to add things of the caller's own
            (e.g. the props of the synthetic data generator).
    """
    cfg = cfg or SceneConfig(**kwargs)
    spec, position, placements = build_spec(cfg)
    if extend is not None:
        extend(spec)
    model = spec.compile()
    data = mujoco.MjData(model)
    for name, q in zip(robot.ARM_JOINTS, _arm_qpos(cfg)):
        data.joint(PANDA_PREFIX + name).qpos[0] = q
        data.actuator(PANDA_PREFIX + name.replace("joint", "actuator")).ctrl[0] = q
    open_q = config.GRIPPER_OPEN_WIDTH / 2
    for finger in ("finger_joint1", "finger_joint2"):
        data.joint(PANDA_PREFIX + finger).qpos[0] = open_q
    data.actuator(PANDA_PREFIX + robot.GRIPPER_ACTUATOR).ctrl[0] = \
        gripper.ctrl_for_gap(config.GRIPPER_OPEN_WIDTH)
    mujoco.mj_forward(model, data)
    scene = TwinScene(spec, model, data, position, placements, cfg)
    if cfg.pool:
        from twin.scenes.pool import pose_pool  # pool.py builds on this module's names

        reserve = [p for p in placements if p.square is None]
        pose_pool(scene, position, [p for p in placements if p.square is not None], cfg.board_pose)
        scene.placements += reserve
    return scene
