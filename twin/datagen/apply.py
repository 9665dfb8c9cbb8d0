"""Writes one image's parameters into the compiled pool scene: no rebuild, no physics step.

:class:`Stage` moves the board body, poses the piece pool, sets the lights and the ambient light
(through :class:`twin.scenes.lights.SceneLights`), the materials, the distractors and the arm
(hence the hand camera), then runs ``mj_forward``.
Every field it touches is set for every image, from the parameters alone, so an image does not
depend on the ones rendered before it in the same process.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import chess
import mujoco
import numpy as np

from twin.datagen import props
from twin.datagen.folds import CREASES, crease_name
from twin.datagen.piece_stretch import PieceShapes
from twin.datagen.proportions import PIECE_MESHES
from twin.kinematics.camera_rig import CameraRig
from twin.core.transforms import quat_z
from twin.datagen.randomize import DISTRACTOR_KINDS, SampleParams
from twin.scenes import placement as placement_mod
from twin.scenes.builder import PARKED_GROUP, PANDA_PREFIX, TwinScene
from twin.scenes.pool import pose_pool
from twin.scenes.lights import SceneLights
from twin.scenes.placement import Placement


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, a, b)
    return out


#: Turns a capsule (axis along z) to lie along x on the table.
_LIE_DOWN = np.array([math.cos(math.pi / 4), 0.0, math.sin(math.pi / 4), 0.0])


@dataclass
class Staged:
    """What :meth:`Stage.apply` set up.

    Attributes:
        placements: The pieces on the board (pool body names, squares, poses).
        arm_qpos: The 7 arm joint angles first set (the hand camera's pose follows from them).
        beside: The captured pieces standing on the table beside the board (pool body names,
            no square).
        meshes: Ids of the piece meshes whose shape changed (:mod:`twin.datagen.piece_stretch`):
            a renderer must upload them again.
        piece_scale: The pieces' shapes as set: :func:`piece_scale` of the parameters.
    """

    placements: list[Placement]
    arm_qpos: np.ndarray
    beside: list[Placement] = field(default_factory=list)
    meshes: list[int] = field(default_factory=list)
    piece_scale: dict[str, list[float]] = field(default_factory=dict)


def piece_scale(params: SampleParams) -> dict[str, list[float]]:
    """The pieces' [width, height] scales an image sets: its set's proportions times its
    board's scale (a larger board comes with larger pieces); empty for the robot's set."""
    k = params.board_scale()
    if k == 1.0:
        return dict(params.piece_scale)
    return {name: [w * k, h * k] for name, (w, h) in
            ((n, params.piece_scale.get(n, (1.0, 1.0))) for n in PIECE_MESHES)}


class Stage:
    """Applies :class:`~twin.datagen.randomize.SampleParams` to a pool scene with the props.

    Args:
        scene: A scene built with ``SceneConfig(pool=True)`` and ``extend=props.add_props``.
    """

    def __init__(self, scene: TwinScene):
        self.scene = scene
        m = scene.model
        self.rig = CameraRig(m, scene.data, prefix=PANDA_PREFIX,
                             panda_path=scene.config.panda_path)
        self._board = m.body("board").id
        self.lights = SceneLights(scene)
        self.shapes = PieceShapes(m)
        self._mats = {name: m.mat(name).id for name in ("board", "piece_white", "piece_black")}
        self._table = m.geom("table").id
        self._board_geom = m.geom("board").id
        self._photo = m.camera("photo").id if mujoco.mj_name2id(
            m, mujoco.mjtObj.mjOBJ_CAMERA, "photo") >= 0 else None
        self._board_half = m.geom_size[self._board_geom, :2].copy()
        # What a person's photo does not show: the robot and its capture box.
        self._robot_geoms = np.array([g for g in range(m.ngeom)
                                      if m.geom(g).name.startswith(PANDA_PREFIX)
                                      or m.body(m.geom_bodyid[g]).name.startswith(PANDA_PREFIX)
                                      or m.geom(g).name.startswith("capture_box")])
        self._robot_groups = m.geom_group[self._robot_geoms].copy()
        self._wall = m.geom("dg_wall").id
        self._folds = {crease: (m.geom(crease_name(crease)).id, m.mat(crease_name(crease)).id)
                       for crease in CREASES}
        self._fold_sizes = {c: m.geom_size[g].copy() for c, (g, _) in self._folds.items()}
        self._distractors = [(m.body(props.distractor_name(i)).id, m.geom(props.distractor_name(i)).id)
                             for i in range(len(DISTRACTOR_KINDS))]

    def _set_material(self, mat_id: int, rgba, specular: float, shininess: float) -> None:
        m = self.scene.model
        m.mat_rgba[mat_id] = rgba
        m.mat_specular[mat_id] = specular
        m.mat_shininess[mat_id] = shininess

    def apply_lights(self, params: SampleParams) -> None:
        """Set the scene's lights and its ambient light from the parameters."""
        self.lights.apply(params.lights, params.ambient)

    def apply_materials(self, params: SampleParams) -> None:
        """Set the board's, the pieces', the table's and the wall's materials."""
        m = self.scene.model
        for name, mat_id in self._mats.items():
            mat = params.materials[name]
            if name == "board":  # the robot's print, or another board's (the wide domain)
                mat_id = m.mat(props.board_material(mat.look)).id
                m.geom_matid[self._board_geom] = mat_id
            self._set_material(mat_id, mat.rgba, mat.specular, mat.shininess)
        for geom, mat, name_of in ((self._table, params.materials["table"], props.table_material),
                                   (self._wall, params.materials["wall"], props.wall_material)):
            mat_id = m.mat(name_of(mat.look)).id
            m.geom_matid[geom] = mat_id
            self._set_material(mat_id, mat.rgba, mat.specular, mat.shininess)

    def apply_distractors(self, params: SampleParams) -> None:
        """Put the active distractors on the table, park the others."""
        m = self.scene.model
        for slot, ((body, geom), d) in enumerate(zip(self._distractors, params.distractors)):
            if not d.active:
                m.body_pos[body] = props.distractor_parking(slot)
                m.geom_group[geom] = PARKED_GROUP
                continue
            quat = quat_z(d.yaw)
            if d.kind == "capsule":
                quat = _quat_mul(quat, _LIE_DOWN)
            m.body_pos[body] = d.pos
            m.body_quat[body] = quat
            m.geom_size[geom] = d.size
            m.geom_rgba[geom] = d.rgba
            m.geom_group[geom] = props.ACTIVE_GROUP

    def apply_folds(self, params: SampleParams) -> None:
        """Show the creases the parameters ask for on the board's top face, park the others."""
        m = self.scene.model
        shown = {f.crease: f for f in params.folds}
        for crease, (geom, mat) in self._folds.items():
            fold = shown.get(crease)
            if fold is None:
                m.geom_group[geom] = PARKED_GROUP
                continue
            across = 1 if crease == "ranks" else 0  # the board axis the crease's width lies on
            m.geom_size[geom] = self._fold_sizes[crease]
            m.geom_size[geom, 1 - across] *= params.board_scale()  # across the whole board
            m.geom_size[geom, across] = fold.width / 2
            m.geom_pos[geom, across] = fold.offset * params.board_scale()
            m.mat_rgba[mat] = fold.rgba
            m.geom_group[geom] = props.ACTIVE_GROUP

    def fold_geoms(self) -> list[int]:
        """The crease strips' geoms (flat on the board: they hide nothing labelled)."""
        return [geom for geom, _ in self._folds.values()]

    def apply(self, params: SampleParams, board: chess.Board) -> Staged:
        """Set the scene up for one image and run ``mj_forward``.

        Raises:
            twin.errors.InvalidFenError: If the pool cannot set up the position.
        """
        m = self.scene.model
        pose = params.pose()
        k = params.board_scale()
        m.body_pos[self._board, :2] = pose.x, pose.y
        m.body_quat[self._board] = quat_z(pose.yaw)
        m.geom_size[self._board_geom, :2] = self._board_half * k  # the print scales with it
        offsets = {chess.parse_square(sq): (v[0] * k, v[1] * k) for sq, v in params.offsets.items()}
        yaws = {chess.parse_square(sq): v for sq, v in params.yaws.items()}
        placements = placement_mod.place_pieces(board, pose, offsets=offsets, yaws=yaws, scale=k)
        beside = [Placement(f"captured_{c.symbol}{i}", chess.Piece.from_symbol(c.symbol), None,
                            (c.pos[0], c.pos[1]), c.yaw) for i, c in enumerate(params.captured)]
        posed = pose_pool(self.scene, board, placements + beside, pose)
        shapes = piece_scale(params)
        meshes = self.shapes.apply(shapes)
        self.apply_lights(params)
        self.apply_materials(params)
        self.apply_distractors(params)
        self.apply_folds(params)
        return Staged([p for p in posed if p.square is not None], self.move_camera(params),
                      [p for p in posed if p.square is None], meshes, shapes)

    def move_camera(self, params: SampleParams) -> np.ndarray:
        """Move the arm for the parameters' camera request, run ``mj_forward``; return the arm.

        A ``photo`` request (a person's camera, :mod:`twin.datagen.photo_camera`) places the
        scene's free ``photo`` camera instead, leaves the arm at the ready view and hides it and
        the capture box (a person's photo of a board shows no robot).
        """
        m = self.scene.model
        request = params.camera
        photo = request.view == "photo"
        if len(self._robot_geoms):
            m.geom_group[self._robot_geoms] = PARKED_GROUP if photo else self._robot_groups
        if photo:
            if self._photo is None:
                raise ValueError("a photo camera request needs a scene built for the wide domain")
            m.cam_pos[self._photo] = request.photo["pos"]
            m.cam_quat[self._photo] = request.photo["quat"]
            m.cam_fovy[self._photo] = request.photo["fovy_deg"]
            request = type(request)("ready", [0.0] * 3, [0.0] * 3)
        arm = self.rig.solve(request)
        mujoco.mj_forward(m, self.scene.data)
        return arm

    def joint_positions(self) -> np.ndarray:
        """Return the 7 arm and 2 finger joint positions of the current state."""
        names = [f"joint{i}" for i in range(1, 8)] + ["finger_joint1", "finger_joint2"]
        return np.array([self.scene.data.joint(PANDA_PREFIX + n).qpos[0] for n in names])
