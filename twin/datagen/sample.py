"""One labelled image from a data set index: draw, stage, render, label, encode.

:class:`SampleMaker` holds one pool scene with the generator's props, its renderer and sensor;
:meth:`SampleMaker.make` turns (index, position) into a :class:`Sample` that depends on nothing
but the data set's config and the index, whichever process makes it and whatever it made before.
"""

from __future__ import annotations

from dataclasses import dataclass

import chess
import numpy as np

from twin import config
from twin.datagen import props
from twin.datagen.apply import Stage, Staged
from twin.datagen.codec import encode_depth, encode_image, encode_labels
from twin.datagen.frames import OCCLUDER, FrameRenderer, RenderSettings
from twin.datagen.randomize import (CameraRequest, SampleParams, draw_camera, draw_params,
                                    params_to_json)
from twin.core.piece_classes import LABEL_SYMBOLS
from twin.datagen.settings import GenerationConfig, sample_seed
from twin.datagen.visibility import VisibilityEstimator
from twin.perception.projection import BoardImageGeometry, project_board
from twin.scenes import culling, render
from twin.scenes.builder import (PANDA_PREFIX, SceneConfig, TwinScene, build_scene,
                                 piece_body_name, pool_parking)
from twin.scenes.sensor import Sensor

#: Camera requests drawn per image before falling back to the unjittered view.
MAX_CAMERA_DRAWS = 20
#: The playing area must lie this far inside the image (fraction of the width).
VIEW_MARGIN = 0.01
#: The view (and camera) of a person's photo (:mod:`twin.datagen.photo_camera`).
PHOTO_VIEW = "photo"


@dataclass
class Sample:
    """One labelled image (arrays per square are indexed by python-chess square, a1 = 0).

    Attributes:
        index: Index in the data set.
        seed: The image's seed (:func:`twin.datagen.settings.sample_seed`).
        fen: The position (full FEN; the side to move is its second field).
        split: ``"train"``, ``"val"`` or ``"test"``.
        image: The encoded image (JPEG or PNG bytes).
        labels: PNG of the label map: square + 1 on a piece's pixels, 255 on the robot,
            distractors and captured pieces beside the board, 0 elsewhere.
        depth: 16-bit PNG of the depth in mm, or None.
        corners_px: (4, 2) playing-area corners a1, h1, h8, a8.
        grid_px: (9, 9, 2) grid points (:func:`twin.board_geometry.grid_points_board`).
        K: (3, 3) intrinsics.
        T_world_cam: (4, 4) camera pose (OpenCV optical frame).
        board_pose: (x, y, yaw, z) of the board.
        joint_qpos: 7 arm and 2 finger joint positions.
        pieces: (64,) class index in :data:`~twin.core.piece_classes.LABEL_SYMBOLS`, -1 empty.
        visible_px, hidden_px: (64,) see :class:`twin.datagen.visibility.Visibility`.
        visibility: (64,) visible share of each piece, NaN on empty squares.
        bbox: (64, 4) (x, y, w, h) of each piece's visible pixels.
        offsets: (64, 2) in-square offset of each piece (board frame, m).
        yaws: (64,) each piece's turn from facing the opponent (rad).
        view: The robot view the camera was jittered around.
        params: The randomized parameters as JSON.
    """

    index: int
    seed: int
    fen: str
    split: str
    image: bytes
    labels: bytes
    depth: bytes | None
    corners_px: np.ndarray
    grid_px: np.ndarray
    K: np.ndarray
    T_world_cam: np.ndarray
    board_pose: np.ndarray
    joint_qpos: np.ndarray
    pieces: np.ndarray
    visible_px: np.ndarray
    hidden_px: np.ndarray
    visibility: np.ndarray
    bbox: np.ndarray
    offsets: np.ndarray
    yaws: np.ndarray
    view: str
    params: str


def build_pool_scene(cfg: GenerationConfig) -> TwinScene:
    """Build the generator's scene: the piece pool, the props (the domain's board looks), the arm
    at the ready view, and the free ``photo`` camera."""
    offscreen = (cfg.width, cfg.height)
    looks = tuple(cfg.ranges.board_looks)

    def extend(spec) -> None:
        props.add_props(spec, board_looks=looks)
        spec.worldbody.add_camera(name=PHOTO_VIEW, pos=[0.0, 0.0, 1.0], fovy=60.0)

    return build_scene(SceneConfig(pool=True, reserve=False, offscreen=offscreen,
                                   arm_pose="ready"), extend=extend)


class SampleMaker:
    """Makes the samples of one data set in one process.

    Args:
        cfg: The data set's config.
        scene: A scene from :func:`build_pool_scene` (built here if not given).
    """

    def __init__(self, cfg: GenerationConfig, scene: TwinScene | None = None):
        self.cfg = cfg
        self.scene = scene or build_pool_scene(cfg)
        model = self.scene.model
        self.stage = Stage(self.scene)
        self.renderer = FrameRenderer(model, RenderSettings(cfg.width, cfg.height,
                                                            cfg.shadow_size, cfg.samples))
        self.sensor = Sensor(cfg.width, cfg.height, cfg.seed)
        self._bodies = [piece_body_name(p.name) for p in pool_parking()]
        self.visibility = VisibilityEstimator(model, self._bodies)
        self.camera = render.camera_name(self.scene, "hand")  # the robot's views' camera
        self.K = render.intrinsics(self.scene, "hand", cfg.width, cfg.height).matrix()
        self.aspect = cfg.width / cfg.height
        self._base_labels = np.zeros(model.ngeom, np.uint8)
        for g in range(model.ngeom):
            name = model.geom(g).name
            if name.startswith(PANDA_PREFIX) or name.startswith("dg_distractor"):
                self._base_labels[g] = OCCLUDER
        self._piece_geoms = {b: model.geom(f"{b}_visual").id for b in self._bodies}
        self._board_geom = model.geom("board").id

    def geom_labels(self, placements: list, beside: list = ()) -> np.ndarray:
        """Label of each model geom for an image: square + 1 on the placed pieces' visual geoms,
        :data:`OCCLUDER` on the robot, the distractors and the pieces standing ``beside`` the
        board, 0 elsewhere."""
        labels = self._base_labels.copy()
        for place in placements:
            labels[self._piece_geoms[piece_body_name(place.name)]] = place.square + 1
        for place in beside:
            labels[self._piece_geoms[piece_body_name(place.name)]] = OCCLUDER
        return labels

    def under_pieces(self) -> list[int]:
        """The flat boxes of label 0 under the board's top face (table, board) and the creases
        on it (:mod:`twin.datagen.folds`, 0.3 mm high): no piece hides behind them, so the
        segmentation leaves them out."""
        board = self._board_geom
        top = self.scene.data.geom_xpos[board][2] + self.scene.model.geom_size[board][2]
        return [g for g in culling.flat_geoms_below(self.scene.model, self.scene.data, top)
                if self._base_labels[g] == 0] + self.stage.fold_geoms()

    def _view(self, params: SampleParams) -> str:
        """The view an image is taken from: the hand camera, or a person's photo camera."""
        return PHOTO_VIEW if params.camera.view == PHOTO_VIEW else "hand"

    def _geometry(self, params: SampleParams, pose: config.BoardPose
                  ) -> tuple[np.ndarray, np.ndarray, BoardImageGeometry]:
        view = self._view(params)
        K = render.intrinsics(self.scene, view, self.cfg.width, self.cfg.height).matrix()
        T = render.extrinsics(self.scene, view)
        return K, T, project_board(pose, K, T, scale=params.board_scale())

    def _in_view(self, geometry: BoardImageGeometry) -> bool:
        return geometry.inside_image(self.cfg.width, self.cfg.height,
                                     margin_px=VIEW_MARGIN * self.cfg.width)

    def _place_camera(self, rng: np.random.Generator, params: SampleParams,
                      pose: config.BoardPose) -> tuple[np.ndarray, np.ndarray, BoardImageGeometry]:
        """Redraw the camera request until the playing area is in view (then: the robot's
        ready view without jitter, a photo camera's fallback too)."""
        K, T, geometry = self._geometry(params, pose)
        centre = np.array([pose.x, pose.y, pose.z])
        while not self._in_view(geometry) and params.camera_draws <= MAX_CAMERA_DRAWS:
            if params.camera_draws < MAX_CAMERA_DRAWS:
                params.camera = draw_camera(rng, self.cfg.ranges, centre, self.aspect)
            else:
                view = "ready" if params.camera.view == PHOTO_VIEW else params.camera.view
                params.camera = CameraRequest(view, [0.0] * 3, [0.0] * 3)
            params.camera_draws += 1
            self.stage.move_camera(params)
            K, T, geometry = self._geometry(params, pose)
        return K, T, geometry

    @staticmethod
    def _square_arrays(board: chess.Board, params: SampleParams):
        pieces = np.full(64, -1, np.int8)
        offsets = np.zeros((64, 2), np.float32)
        yaws = np.zeros(64, np.float32)
        for square, piece in board.piece_map().items():
            pieces[square] = LABEL_SYMBOLS.index(piece.symbol())
            offsets[square] = params.offsets[chess.square_name(square)]
            yaws[square] = params.yaws[chess.square_name(square)]
        return pieces, offsets, yaws

    def staged(self, params: SampleParams, board: chess.Board) -> Staged:
        """Stage an image's scene (:meth:`twin.datagen.apply.Stage.apply`) and bring the
        renderer's meshes and the visibility's hulls to the pieces' shapes it set."""
        staged = self.stage.apply(params, board)
        self.renderer.upload_meshes(staged.meshes)
        self.visibility.stretch(staged.piece_scale)
        return staged

    def make(self, index: int, fen: str, split: str) -> Sample:
        """Make the sample of a data set index showing a position.

        Raises:
            twin.errors.InvalidFenError: If the piece pool cannot set up the position.
        """
        seed = sample_seed(self.cfg.seed, index)
        rng = np.random.default_rng(seed)
        board = chess.Board(fen)
        params = draw_params(rng, board, self.cfg.ranges, self.aspect)
        staged = self.staged(params, board)
        pose = params.pose()
        K, T, geometry = self._place_camera(rng, params, pose)
        if params.camera.view != PHOTO_VIEW and params.square_size != config.SQUARE_SIZE:
            # A redraw left the person's photo for the robot's view: the robot's own board.
            params.square_size = config.SQUARE_SIZE
            staged = self.staged(params, board)
            K, T, geometry = self._geometry(params, pose)
        placements = staged.placements
        self.renderer.update(self.scene.data, render.camera_name(self.scene, self._view(params)))
        bgr, depth = self.renderer.bgr(depth=self.cfg.depth)
        labels = self.renderer.labels(self.geom_labels(placements, staged.beside),
                                      self.under_pieces())
        vis = self.visibility.estimate(labels, placements, self.scene.data, K, T)
        bgr, params.sensor.auto_gains = self.sensor.apply(bgr, params.sensor)
        pieces, offsets, yaws = self._square_arrays(board, params)
        return Sample(
            index=index, seed=seed, fen=board.fen(), split=split,
            image=encode_image(bgr, self.cfg.image_format, params.sensor.jpeg_quality),
            labels=encode_labels(labels),
            depth=encode_depth(depth) if depth is not None else None,
            corners_px=geometry.corners_px.astype(np.float32),
            grid_px=geometry.grid_px.astype(np.float32),
            K=K, T_world_cam=T,
            board_pose=np.array([pose.x, pose.y, pose.yaw, pose.z]),
            joint_qpos=self.stage.joint_positions(),
            pieces=pieces, visible_px=vis.visible_px.astype(np.int32),
            hidden_px=vis.hidden_px.astype(np.int32), visibility=vis.ratio.astype(np.float32),
            bbox=vis.bbox, offsets=offsets, yaws=yaws, view=params.camera.view,
            params=params_to_json(params),
        )

    def close(self) -> None:
        """Free the renderer."""
        self.renderer.close()
