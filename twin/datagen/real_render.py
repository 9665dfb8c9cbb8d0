"""The renderer of the real sets: the twin's scene posed as the real set's photos and rendered.

:class:`RealSetRenderer` builds one scene for a kind of real set and sets the domain
(:mod:`twin.datagen.real_domain`: lights, materials, camera) once; per photo only the pieces
move:

* ``piece-square``: the 63 pieces of the protocol's start layout, moved to their squares of
  ``layout(c, r)`` (:mod:`twin.core.piece_square_protocol`) on their square centres, kings and
  knights turned by ``rotation_deg(piece, k)``;
* ``game``: the generator's piece pool posed as a position, every piece facing the opponent.

Each photo is rendered through the hand camera in the recognition view, vignetted and passed
through the sensor model with a noise pattern drawn from the seed and the photo's name.
"""

from __future__ import annotations

import math
import zlib

import chess
import numpy as np

from twin import config
from twin.core import piece_square_protocol as protocol
from twin.datagen.errors import RealSetError
from twin.datagen.real_domain import REAL_DOMAIN, RECOGNITION_VIEW, RealDomain
from twin.scenes.sensor import NOISE_MARGIN

__all__ = ["KINDS", "RealSetRenderer", "placement_xy"]

#: The two kinds of real set.
KINDS = ("piece-square", "game")
#: The hand camera's name in :mod:`twin.scenes.render`.
_HAND = "hand"


class RealSetRenderer:
    """Renders photos of one kind of real set in :data:`REAL_DOMAIN` (or another domain).

    For ``"piece-square"`` the scene holds the 63 pieces of the start layout, which are moved
    to their squares of each layout (the real set's pieces are the same pieces, moved); for
    ``"game"`` it is the generator's piece pool. The domain (lights, materials, camera) is set
    once; per photo only the pieces move.

    Args:
        kind: ``"piece-square"`` or ``"game"``.
        width, height: Image size (px).
        seed: Seed of the sensor noise.
        domain: The look.
    """

    def __init__(self, kind: str, width: int, height: int, seed: int = 0,
                 domain: RealDomain = REAL_DOMAIN):
        from twin.datagen import props
        from twin.datagen.apply import Stage
        from twin.datagen.frames import FrameRenderer, RenderSettings
        from twin.scenes import render
        from twin.scenes.builder import SceneConfig, build_scene
        from twin.scenes.sensor import Sensor

        if kind not in KINDS:
            raise RealSetError(f"kind must be one of {KINDS}, got {kind!r}")
        self.kind, self.width, self.height, self.seed = kind, int(width), int(height), int(seed)
        self.domain = domain
        self.pose = domain.board_pose()
        fen = (protocol.START_LAYOUT + " w - - 0 1") if kind == "piece-square" else chess.STARTING_FEN
        self.scene = build_scene(SceneConfig(fen=fen, board_pose=self.pose, pool=kind == "game",
                                             reserve=False, offscreen=(self.width, self.height),
                                             arm_pose=RECOGNITION_VIEW), extend=props.add_props)
        self._start = {p.square: p for p in self.scene.placements}  # piece-square scene only
        stage = Stage(self.scene)
        params = domain.sample_params()
        stage.apply_lights(params)
        stage.apply_materials(params)
        stage.apply_distractors(params)
        stage.move_camera(params)
        self.renderer = FrameRenderer(self.scene.model, RenderSettings(
            self.width, self.height, domain.shadow_size, domain.samples))
        try:
            self.sensor = Sensor(self.width, self.height, self.seed)
            self._camera = render.camera_name(self.scene, _HAND)
            self._vignette = self._vignette_map()
            self._check_view()
        except BaseException:
            self.renderer.close()
            raise

    def _vignette_map(self) -> np.ndarray | None:
        if self.domain.vignetting <= 0:
            return None
        y, x = np.mgrid[0:self.height, 0:self.width].astype(np.float32)
        cx, cy = (self.width - 1) / 2, (self.height - 1) / 2
        r2 = ((x - cx) ** 2 + (y - cy) ** 2) / (cx ** 2 + cy ** 2)  # 1 in the corners
        return (1.0 - self.domain.vignetting * r2)[..., None]

    def _check_view(self) -> None:
        from twin.perception.projection import project_board

        record = self.camera_record()
        geometry = project_board(self.pose, np.array(record["K"]), np.array(record["T_world_cam"]))
        if not geometry.inside_image(self.width, self.height):
            raise RealSetError(f"the board is not wholly in the {self.width}x{self.height} image "
                               "of the recognition view")

    def camera_record(self) -> dict:
        """Return the hand camera's record (:func:`twin.scenes.render.camera_record`) with the
        true board pose (``board_pose``: x, y, z in m, yaw in rad) and the robot view."""
        from twin.scenes import render

        record = render.camera_record(self.scene, _HAND, self.width, self.height)
        record["robot_view"] = RECOGNITION_VIEW
        record["board_pose"] = {"x": self.pose.x, "y": self.pose.y, "yaw": self.pose.yaw,
                                "z": self.pose.z}
        return record

    def pose_layout(self, name: str) -> chess.BaseBoard:
        """Put the pieces of a piece-square photo (``img_C{c}_R{r}_r{k}.png``) on the board."""
        import mujoco

        from twin.scenes import placement
        from twin.scenes.builder import set_piece_pose

        if self.kind != "piece-square":
            raise RealSetError("pose_layout needs a piece-square renderer")
        c, r, k = protocol.parse_image_name(name)
        board = protocol.layout(c, r)
        for start_square, place in self._start.items():
            square = protocol.shifted_square(start_square, c, r)
            assert board.piece_at(square) == place.piece
            xy = placement_xy(square, self.pose)
            yaw = placement.facing_yaw(place.piece, self.pose.yaw) + math.radians(
                protocol.rotation_deg(place.piece, k))
            set_piece_pose(self.scene.data, place.name, (xy[0], xy[1], self.pose.z), yaw)
        mujoco.mj_forward(self.scene.model, self.scene.data)
        return board

    def pose_position(self, fen: str) -> chess.Board:
        """Put a position's pieces on their square centres, facing the opponent (game set)."""
        from twin.scenes import placement
        from twin.scenes.pool import pose_pool

        if self.kind != "game":
            raise RealSetError("pose_position needs a game renderer")
        board = placement.parse_fen(fen)
        pose_pool(self.scene, board, placement.place_pieces(board, self.pose), self.pose)
        return board

    def render(self, name: str) -> np.ndarray:
        """Render the current scene as photo ``name``: (H, W, 3) uint8 BGR, sensor applied."""
        self.renderer.update(self.scene.data, self._camera)
        bgr, _ = self.renderer.bgr()
        if self._vignette is not None:
            bgr = np.clip(bgr.astype(np.float32) * self._vignette + 0.5, 0, 255).astype(np.uint8)
        rng = np.random.default_rng([self.seed, zlib.crc32(name.encode())])
        params = self.domain.sensor_params(rng.integers(0, NOISE_MARGIN, size=2).tolist())
        out, _ = self.sensor.apply(bgr, params)
        return np.ascontiguousarray(out)

    def photo(self, name: str, fen: str | None = None) -> np.ndarray:
        """Pose and render one photo of this renderer's kind (``fen`` for the game set)."""
        if self.kind == "piece-square":
            self.pose_layout(name)
        else:
            if fen is None:
                raise RealSetError(f"{name}: a game-set photo needs its FEN")
            self.pose_position(fen)
        return self.render(name)

    def close(self) -> None:
        """Free the renderer."""
        self.renderer.close()

    def __enter__(self) -> "RealSetRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def placement_xy(square: chess.Square, pose: config.BoardPose) -> tuple[float, float]:
    """Return the world (x, y) of a square's centre."""
    from twin import board_geometry

    xy = board_geometry.board_to_world(board_geometry.square_centre_board(square), pose)[:2]
    return float(xy[0]), float(xy[1])

