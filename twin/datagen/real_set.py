"""The real robot's data sets rendered in the twin: the piece-square set and the game set G.

The paper fine-tunes its classifiers on photos of the real board (SPEC, "The real piece-square
set"): 160 photos of one board in the piece-square protocol
(:mod:`twin.datagen.piece_square_protocol`), and tests them on the game set G, every position of
two replayed games. This module renders both in the twin, as folders of PNG photos that
:class:`twin.datagen.photo_set.PhotoSet` reads exactly like a folder of real photos:

* ``piece-square``: ``img_C{c}_R{r}_r{k}.png``, the 63 pieces of ``layout(c, r)`` on their square
  centres, kings and knights turned by ``rotation_deg(piece, k)``;
* ``game``: ``g{game}_p{ply:03d}.png``, the start position and the position after every ply of
  chosen games of a PGN file, with ``positions.json`` (image name -> FEN).

Beside the photos: ``cameras.json`` (image name -> :func:`twin.scenes.render.camera_record` of
the hand camera, plus the true ``board_pose``) and ``manifest.json`` (what made the folder and
the domain it was rendered in).

**Domain.** A fine-tuning set is only worth something if it differs from the synthetic training
set, as real photos do. Every photo of a folder is rendered in one fixed domain,
:data:`REAL_DOMAIN` (one physical board, photographed again and again under the same lamps),
chosen outside the synthetic generator's :class:`~twin.datagen.randomize.Ranges`: a cool
blue-grey glossy board, pale grey-blue and red-mahogany lacquered pieces, a green baize table, a
low warm (2,600 K) key lamp from the side with a cool (9,000 K) window fill and little ambient
light, and a softer, noisier camera with a stronger white-balance error, a steeper response and
vignetting, stored losslessly (the synthetic images are always JPEG). :func:`domain_gap` lists
every parameter outside the training ranges; the manifest records it. The camera is the robot's
hand camera in the recognition ("ready") pose with a small fixed offset, as the real robot takes
its photos from one pose.

Rendering is resumable: each PNG is written to a temporary file and renamed, so a photo that
exists is complete; photos already present (and of the right size) are skipped.
"""

from __future__ import annotations

import errno
import fnmatch
import json
import logging
import math
import os
import platform
import sys
import time
import zlib
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import chess
import numpy as np

from twin.files import sha256_file
from twin import config
from twin.datagen import piece_square_protocol as protocol
from twin.datagen.errors import DatagenError, DatasetDirError, DiskFullError, PgnError
from twin.errors import OutputError
from twin.datagen.randomize import (DISTRACTOR_KINDS, LIGHTS, NOISE_MARGIN, TABLE_LOOKS, WALL_LOOKS, CameraRequest,
                                    DistractorParams, LightParams, MaterialParams, Ranges,
                                    SampleParams, SensorParams, kelvin_to_rgb)

__all__ = [
    "KINDS",
    "CAMERAS",
    "MANIFEST",
    "POSITIONS",
    "FORMAT",
    "RECOGNITION_VIEW",
    "RealDomain",
    "REAL_DOMAIN",
    "RenderReport",
    "RealSetError",
    "domain_gap",
    "select_names",
    "game_image_name",
    "read_games",
    "game_positions",
    "RealSetRenderer",
    "render_piece_square",
    "render_game_set",
    "png_complete",
]

#: The two kinds of folder.
KINDS = ("piece-square", "game")
#: File names beside the photos.
CAMERAS = "cameras.json"
MANIFEST = "manifest.json"
POSITIONS = "positions.json"
#: ``format`` of the manifest of a rendered folder.
FORMAT = "chess-twin-real-set"
FORMAT_VERSION = 1
#: The robot view of every photo: the pose the robot recognizes positions from (SPEC, "Camera").
RECOGNITION_VIEW = "ready"
#: The hand camera's name in :mod:`twin.scenes.render`.
_HAND = "hand"

log = logging.getLogger(__name__)


class RealSetError(DatagenError, ValueError):
    """An argument of a real-set render that cannot be used (image names, game numbers, size)."""


# ------------------------------------------------------------------------------------------
# The domain
# ------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RealDomain:
    """The fixed look of a rendered real set (one board, one room, one camera).

    Angles in degrees, lengths in metres, colours linear RGB in [0, 1]. Azimuths are measured
    in the world's xy plane from +x (the h-file side) towards +y (away from the robot), around
    the board centre; elevations above the table.

    Attributes:
        board_offset: The board's (dx, dy) from its nominal placement (m) and its turn (deg).
        camera_shift: Fixed shift of the hand camera from the ready view (m, world axes).
        camera_turn_deg: Fixed turn of the hand camera about the world axes (deg).
        key_*: The key spot lamp: colour temperature, intensity, azimuth, elevation, distance,
            cone half-angle, spot exponent; it casts shadows.
        fill_*: The fill light (directional, a window): temperature, intensity, azimuth,
            elevation.
        ceiling_on: Whether the ceiling light is on.
        ambient: Ambient light level.
        board_rgb, board_specular, board_shininess: The board's tint (multiplying its printed
            texture) and gloss.
        white_rgb, black_rgb, piece_specular, piece_shininess: The pieces' colours and gloss.
        table_look, table_rgb: The table's look (:data:`~twin.datagen.randomize.TABLE_LOOKS`)
            and colour.
        wall_look, wall_rgb: The back wall's look and colour.
        exposure_stops, gamma, white_balance, blur_sigma, noise_sigma: The sensor
            (:class:`~twin.datagen.randomize.SensorParams`; blur sigma in px at 1920 px width).
        vignetting: Light lost in the image corners (fraction; the synthetic set has none).
        shadow_size: Shadow map side (px).
        samples: Multisampling of the renders.
    """

    board_offset: tuple[float, float, float] = (0.006, 0.006, 1.2)
    camera_shift: tuple[float, float, float] = (0.004, -0.005, 0.003)
    camera_turn_deg: tuple[float, float, float] = (0.4, -0.3, 0.2)
    key_kelvin: float = 2600.0
    key_intensity: float = 1.05
    key_azimuth_deg: float = 200.0
    key_elevation_deg: float = 24.0
    key_distance: float = 2.6
    key_cutoff_deg: float = 16.0
    key_exponent: float = 2.0
    fill_kelvin: float = 9000.0
    fill_intensity: float = 0.50
    fill_azimuth_deg: float = 330.0
    fill_elevation_deg: float = 14.0
    ceiling_on: bool = False
    ambient: float = 0.04
    board_rgb: tuple[float, float, float] = (0.74, 0.86, 0.92)
    board_specular: float = 0.55
    board_shininess: float = 0.85
    white_rgb: tuple[float, float, float] = (0.70, 0.74, 0.79)
    black_rgb: tuple[float, float, float] = (0.36, 0.09, 0.07)
    piece_specular: float = 0.80
    piece_shininess: float = 0.95
    table_look: str = "fabric"
    table_rgb: tuple[float, float, float] = (0.10, 0.28, 0.14)
    wall_look: str = "plain"
    wall_rgb: tuple[float, float, float] = (0.78, 0.50, 0.38)
    exposure_stops: float = 0.6
    gamma: float = 1.2
    white_balance: tuple[float, float, float] = (1.09, 1.0, 0.90)
    blur_sigma: float = 1.8
    noise_sigma: float = 6.0
    vignetting: float = 0.30
    shadow_size: int = 2048
    samples: int = 0

    def __post_init__(self):
        if self.table_look not in TABLE_LOOKS or self.wall_look not in WALL_LOOKS:
            raise RealSetError(f"unknown table or wall look: {self.table_look!r}, {self.wall_look!r}")

    def to_dict(self) -> dict:
        """Return the domain as JSON-ready values."""
        return asdict(self)

    def board_pose(self) -> config.BoardPose:
        """Return the board's pose."""
        nominal = config.BoardPose()
        dx, dy, dyaw = self.board_offset
        return config.BoardPose(x=nominal.x + dx, y=nominal.y + dy,
                                yaw=nominal.yaw + math.radians(dyaw), z=nominal.z)

    def _light(self, name: str, kelvin: float, intensity: float, azimuth: float, elevation: float,
               distance: float, directional: bool, shadow: bool, cutoff: float,
               exponent: float) -> LightParams:
        pose = self.board_pose()
        target = np.array([pose.x, pose.y, pose.z])
        az, el = math.radians(azimuth), math.radians(elevation)
        pos = target + distance * np.array([math.cos(el) * math.cos(az),
                                            math.cos(el) * math.sin(az), math.sin(el)])
        direction = (target - pos) / np.linalg.norm(target - pos)
        colour = kelvin_to_rgb(kelvin)
        return LightParams(name=name, active=True, directional=directional, pos=pos.tolist(),
                           dir=direction.tolist(), kelvin=kelvin, intensity=intensity,
                           diffuse=(intensity * colour).tolist(),
                           specular=(0.3 * colour).tolist(), castshadow=shadow,
                           cutoff_deg=cutoff, exponent=exponent)

    def sample_params(self) -> SampleParams:
        """Return the domain as the synthetic generator's parameters (pieces not included).

        The result drives :class:`twin.datagen.apply.Stage`'s lights, materials, distractors
        (all parked) and camera.
        """
        key = self._light("key", self.key_kelvin, self.key_intensity, self.key_azimuth_deg,
                          self.key_elevation_deg, self.key_distance, False, True,
                          self.key_cutoff_deg, self.key_exponent)
        fill = self._light("fill", self.fill_kelvin, self.fill_intensity, self.fill_azimuth_deg,
                           self.fill_elevation_deg, 2.0, True, False, 60.0, 1.0)
        ceiling = self._light("ceiling", 4000.0, 0.2, 0.0, 89.0, 2.2, False, False, 60.0, 1.0)
        ceiling.active = self.ceiling_on
        lights = {light.name: light for light in (key, fill, ceiling)}
        rgba = lambda rgb: [*map(float, rgb), 1.0]  # noqa: E731
        materials = {
            "board": MaterialParams("printed", rgba(self.board_rgb), self.board_specular,
                                    self.board_shininess),
            "piece_white": MaterialParams("lacquer", rgba(self.white_rgb), self.piece_specular,
                                          self.piece_shininess),
            "piece_black": MaterialParams("lacquer", rgba(self.black_rgb), self.piece_specular,
                                          self.piece_shininess),
            "table": MaterialParams(self.table_look, rgba(self.table_rgb), 0.02, 0.05),
            "wall": MaterialParams(self.wall_look, rgba(self.wall_rgb), 0.02, 0.05),
        }
        distractors = [DistractorParams(kind, False, [0.02, 0.02, 0.02], [0.0, 0.0, 0.0], 0.0,
                                        [0.5, 0.5, 0.5, 1.0]) for kind in DISTRACTOR_KINDS]
        camera = CameraRequest(RECOGNITION_VIEW, list(self.camera_shift),
                               [math.radians(v) for v in self.camera_turn_deg])
        pose = self.board_pose()
        return SampleParams(board_pose=[pose.x, pose.y, pose.yaw], offsets={}, yaws={},
                            lights=[lights[name] for name in LIGHTS], ambient=self.ambient,
                            materials=materials, distractors=distractors, camera=camera,
                            sensor=self.sensor_params([0, 0]))

    def sensor_params(self, noise_shift: Sequence[int]) -> SensorParams:
        """Return the sensor effects, with the noise pattern cut at ``noise_shift``."""
        wb = np.asarray(self.white_balance, float)
        return SensorParams(exposure_stops=self.exposure_stops, gamma=self.gamma,
                            white_balance=(wb / wb.mean()).tolist(), blur_sigma=self.blur_sigma,
                            noise_sigma=self.noise_sigma, noise_shift=[int(v) for v in noise_shift],
                            jpeg_quality=100)


#: The domain of every rendered real set (see the module docstring).
REAL_DOMAIN = RealDomain()


def _colour_in_palette(rgb, palette: Iterable, spread: float) -> bool:
    """Whether the generator can draw ``rgb`` from a palette colour varied as
    :func:`twin.datagen.randomize._jitter` does (brightness 1 +- spread, each channel
    1 +- spread / 3)."""
    rgb = np.asarray(rgb, float)
    for ref in palette:
        ratio = rgb / np.asarray(ref, float)
        level = float(np.clip(np.median(ratio), 1 - spread, 1 + spread))
        tint = ratio / level
        if np.all(tint >= 1 - spread / 3 - 1e-9) and np.all(tint <= 1 + spread / 3 + 1e-9):
            return True
    return False


def domain_gap(domain: RealDomain = REAL_DOMAIN, ranges: Ranges = Ranges()) -> dict[str, str]:
    """Return the domain's parameters that lie outside what the synthetic generator draws.

    Compares with :class:`~twin.datagen.randomize.Ranges` and with the fixed palettes and
    spans inside :mod:`twin.datagen.randomize` (light elevations and distances, board tint,
    piece, table and wall colours, gloss). Returns parameter -> "value (training: ...)".
    """
    from twin.datagen import randomize as rz

    gap: dict[str, str] = {}

    def span(name: str, value: float, lo: float, hi: float) -> None:
        if not lo <= value <= hi:
            gap[name] = f"{value} (training: {lo} to {hi})"

    def palette(name: str, rgb, colours, spread: float, what: str) -> None:
        if not _colour_in_palette(rgb, colours, spread):
            gap[name] = f"{list(rgb)} (training: {what})"

    span("key_kelvin", domain.key_kelvin, *ranges.kelvin)
    span("fill_kelvin", domain.fill_kelvin, *ranges.kelvin)
    span("key_intensity", domain.key_intensity, *ranges.key_intensity)
    span("fill_intensity", domain.fill_intensity, *ranges.fill_intensity)
    span("key_elevation_deg", domain.key_elevation_deg, 35.0, 75.0)
    span("key_distance", domain.key_distance, 1.2, 2.2)
    span("key_cutoff_deg", domain.key_cutoff_deg, *ranges.key_cutoff_deg)
    span("fill_elevation_deg", domain.fill_elevation_deg, 20.0, 60.0)
    span("ambient", domain.ambient, *ranges.ambient)
    span("exposure_stops", domain.exposure_stops, *ranges.exposure_stops)
    span("gamma", domain.gamma, *ranges.gamma)
    wb = np.asarray(domain.white_balance, float)
    span("white_balance_error", round(float(np.abs(wb / wb.mean() - 1.0).max()), 3), 0.0,
         ranges.white_balance)
    span("blur_sigma", domain.blur_sigma, *ranges.blur_sigma)
    span("noise_sigma", domain.noise_sigma, *ranges.noise_sigma)
    span("vignetting", domain.vignetting, 0.0, 0.0)
    gap["image_format"] = (f"png, lossless (training: jpeg quality {ranges.jpeg_quality[0]} "
                           f"to {ranges.jpeg_quality[1]})")
    # Board tint: the generator draws (1, 0.88-1.0, 0.72-0.95) x 0.78-1.05 (warm: R >= G > B).
    r, g, b = domain.board_rgb
    if not (0.88 <= g / r <= 1.0 and 0.72 <= b / r <= 0.95 and 0.78 <= r <= 1.05):
        gap["board_rgb"] = (f"{list(domain.board_rgb)} (training: (1, 0.88-1.0, 0.72-0.95) "
                            "x 0.78-1.05, warm wood tones)")
    span("board_specular", domain.board_specular, 0.05, 0.35)
    span("board_shininess", domain.board_shininess, 0.1, 0.6)
    palette("white_rgb", domain.white_rgb, rz._WHITE_PIECES.values(), 0.08,
            "ivory, boxwood, maple, white plastic, +-8 %")
    palette("black_rgb", domain.black_rgb, rz._BLACK_PIECES.values(), 0.08,
            "ebony, rosewood, walnut, black plastic, +-8 %")
    span("piece_specular", domain.piece_specular, 0.15, 0.6)
    span("piece_shininess", domain.piece_shininess, 0.2, 0.8)
    palette("table_rgb", domain.table_rgb, rz._TABLE_COLOURS, 0.12,
            "lab-table greys, beige and browns, +-12 %")
    palette("wall_rgb", domain.wall_rgb, rz._WALL_COLOURS, 0.06,
            "off-whites, greys, pale blue, beige, +-6 %")
    return gap


# ------------------------------------------------------------------------------------------
# Names, games
# ------------------------------------------------------------------------------------------
def select_names(all_names: Sequence[str], spec: str | Sequence[str] | None) -> list[str]:
    """Select image names: a comma-separated list (or a sequence) of names and glob patterns.

    Returns the selected names in the order of ``all_names`` (all of them for None).

    Raises:
        RealSetError: A plain name that is not in ``all_names``, or nothing selected.
    """
    if spec is None:
        return list(all_names)
    tokens = [t.strip() for t in (spec.split(",") if isinstance(spec, str) else spec)]
    tokens = [t for t in tokens if t]
    chosen: set[str] = set()
    known = set(all_names)
    for token in tokens:
        if any(ch in token for ch in "*?["):
            matched = fnmatch.filter(all_names, token)
            if not matched:
                raise RealSetError(f"--images: pattern {token!r} matches no image of this set")
            chosen.update(matched)
        elif token in known:
            chosen.add(token)
        else:
            raise RealSetError(f"--images: {token!r} is not an image of this set "
                               f"(e.g. {all_names[0]!r})")
    if not chosen:
        raise RealSetError("--images selects no image")
    return [n for n in all_names if n in chosen]


def game_image_name(game: int, ply: int) -> str:
    """Return the photo name of a game-set position: ``g{game}_p{ply:03d}.png``."""
    return f"g{game}_p{ply:03d}.png"


def read_games(pgn: str | os.PathLike, numbers: Sequence[int]) -> dict[int, chess.pgn.Game]:
    """Read games of a PGN file by their 1-based numbers in file order.

    Raises:
        PgnError: A missing or unreadable file, a file without games, a game number out of
            range, or a chosen game python-chess cannot parse (illegal moves) or without moves.
    """
    import chess.pgn

    from twin.datagen.positions import _games

    path = Path(pgn)
    wanted = sorted(set(int(n) for n in numbers))
    if not wanted:
        raise PgnError("no game numbers given")
    if wanted[0] < 1:
        raise PgnError(f"game numbers are 1-based, got {wanted[0]}")
    found: dict[int, chess.pgn.Game] = {}
    count = 0
    pgn_log = logging.getLogger("chess.pgn")
    level = pgn_log.level
    pgn_log.setLevel(logging.CRITICAL)  # python-chess logs every illegal move; we raise instead
    try:
        for count, game in enumerate(_games(path), start=1):
            if count in wanted:
                found[count] = game
            if count >= wanted[-1]:
                break
    finally:
        pgn_log.setLevel(level)
    if count == 0:
        raise PgnError(f"{path} holds no game that python-chess can parse")
    missing = [n for n in wanted if n not in found]
    if missing:
        raise PgnError(f"{path} holds {count} games; no game number {missing[0]}")
    for n, game in found.items():
        if game.errors:
            raise PgnError(f"{path}, game {n}: python-chess cannot parse it: {game.errors[0]}")
        if game.next() is None:
            raise PgnError(f"{path}, game {n} has no moves (is the file a PGN file?)")
    return found


def game_positions(pgn: str | os.PathLike, numbers: Sequence[int]) -> dict[str, str]:
    """Return image name -> FEN of every position of the chosen games (start and every ply).

    Raises:
        PgnError: See :func:`read_games`; also a position the scene's piece pool cannot set up.
    """
    from twin.datagen.positions import fits_pool

    out: dict[str, str] = {}
    games = read_games(pgn, numbers)
    for n in [int(v) for v in dict.fromkeys(numbers)]:
        game = games[n]
        board = game.board()
        out[game_image_name(n, 0)] = board.fen()
        for ply, move in enumerate(game.mainline_moves(), start=1):
            board.push(move)
            out[game_image_name(n, ply)] = board.fen()
    for name, fen in out.items():
        if not fits_pool(fen):
            raise PgnError(f"{name}: position {fen} has more pieces of a type than the twin's "
                           "piece pool holds")
    return out


# ------------------------------------------------------------------------------------------
# Files
# ------------------------------------------------------------------------------------------
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"


def png_complete(path: str | os.PathLike, width: int | None = None,
                 height: int | None = None) -> bool:
    """Whether a file is a whole PNG (signature, header, end chunk) of the given size."""
    try:
        with open(path, "rb") as f:
            head = f.read(24)
            f.seek(0, os.SEEK_END)
            if f.tell() < 45:
                return False
            f.seek(-len(_PNG_END), os.SEEK_END)
            tail = f.read()
    except OSError:
        return False
    if head[:8] != _PNG_SIGNATURE or head[12:16] != b"IHDR" or tail != _PNG_END:
        return False
    w, h = int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    return (width is None or w == width) and (height is None or h == height)


def _write_atomic(path: Path, blob: bytes) -> None:
    """Write a file through a temporary file and a rename (a file that exists is whole).

    Raises:
        DiskFullError: The disk is full (the files written before are kept).
        twin.errors.OutputError: Another write error.
    """
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            f.write(blob)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            if exc.errno == errno.ENOSPC:
                raise DiskFullError(f"the disk is full writing {path}; the photos written so "
                                    "far are kept: free space and run the same command again"
                                    ) from None
            raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
        raise


def _write_json(path: Path, values) -> None:
    _write_atomic(path, (json.dumps(values, indent=1) + "\n").encode())


# ------------------------------------------------------------------------------------------
# Rendering
# ------------------------------------------------------------------------------------------
def _quat_z(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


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
        from twin.datagen.sensor import Sensor
        from twin.scenes import render
        from twin.scenes.builder import SceneConfig, build_scene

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
        stage._apply_lights(params)
        stage._apply_materials(params)
        stage._apply_distractors(params)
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

    def _set_piece(self, body: str, xy, yaw: float) -> None:
        joint = self.scene.data.joint(f"{body}_free")
        joint.qpos[:3] = (xy[0], xy[1], self.pose.z)
        joint.qpos[3:] = _quat_z(yaw)
        joint.qvel[:] = 0.0

    def pose_layout(self, name: str) -> chess.BaseBoard:
        """Put the pieces of a piece-square photo (``img_C{c}_R{r}_r{k}.png``) on the board."""
        import mujoco

        from twin.scenes import placement
        from twin.scenes.builder import piece_body_name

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
            self._set_piece(piece_body_name(place.name), xy, yaw)
        mujoco.mj_forward(self.scene.model, self.scene.data)
        return board

    def pose_position(self, fen: str) -> chess.Board:
        """Put a position's pieces on their square centres, facing the opponent (game set)."""
        from twin.scenes import placement
        from twin.scenes.builder import pose_pool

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


def encode_png(bgr: np.ndarray) -> bytes:
    """Encode a BGR image as PNG."""
    import cv2

    ok, buf = cv2.imencode(".png", bgr, [cv2.IMWRITE_PNG_COMPRESSION, 1])
    if not ok:
        raise RealSetError("OpenCV could not encode the image as PNG")
    return buf.tobytes()


# ------------------------------------------------------------------------------------------
# Folders
# ------------------------------------------------------------------------------------------
@dataclass
class RenderReport:
    """What a render run did.

    Attributes:
        folder: The folder.
        kind: ``"piece-square"`` or ``"game"``.
        requested: The photos asked for in this run.
        made: Photos rendered in this run.
        skipped: Photos already present and complete.
        seconds: Wall time of the run (build included).
        render_seconds: Wall time of the photos rendered (pose, render, sensor, PNG, write).
    """

    folder: Path
    kind: str
    requested: int
    made: int
    skipped: int
    seconds: float
    render_seconds: float = 0.0
    names: list[str] = field(default_factory=list)

    @property
    def seconds_per_image(self) -> float:
        """Render time per photo made (0 if none)."""
        return self.render_seconds / self.made if self.made else 0.0


class _Progress:
    """tqdm if installed, else one line per photo on stderr; nothing when disabled."""

    def __init__(self, total: int, initial: int, enabled: bool, desc: str):
        self.bar = None
        self.enabled, self.total, self.count = enabled, total, initial
        if not enabled:
            return
        try:
            from tqdm import tqdm
        except ImportError:
            return
        self.bar = tqdm(total=total, initial=initial, unit="img", desc=desc, file=sys.stderr,
                        dynamic_ncols=True)

    def update(self, name: str) -> None:
        self.count += 1
        if self.bar is not None:
            self.bar.set_postfix_str(name, refresh=False)
            self.bar.update(1)
        elif self.enabled:
            print(f"{self.count}/{self.total} {name}", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _made_by(argv: Sequence[str] | None) -> dict:
    import mujoco

    import twin

    return {"tool": "twin datagen", "twin_version": twin.__version__,
            "mujoco_version": mujoco.__version__, "python": platform.python_version(),
            "machine": platform.node(),
            "command": list(argv) if argv is not None else None,
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds")}


def _identity(kind: str, width: int, height: int, seed: int, domain: RealDomain,
              extra: dict | None = None) -> dict:
    identity = {"kind": kind, "width": width, "height": height, "seed": seed,
                "view": RECOGNITION_VIEW, "domain": domain.to_dict(), **(extra or {})}
    return json.loads(json.dumps(identity))  # as the manifest stores it (tuples -> lists)


def _prepare_folder(out: Path, identity: dict, argv: Sequence[str] | None, names: list[str],
                    domain: RealDomain) -> dict:
    """Create the folder or check that it holds the same set; return the manifest."""
    path = out / MANIFEST
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DatasetDirError(f"cannot create {out}: {exc.strerror or exc}") from None
    if not out.is_dir():
        raise DatasetDirError(f"{out} is not a folder")
    if path.exists():
        try:
            manifest = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise DatasetDirError(f"cannot read {path}: {exc}") from None
        if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
            raise DatasetDirError(f"{out} holds another kind of data set ({MANIFEST} is not a "
                                  f"{FORMAT} manifest)")
        old = manifest.get("identity", {})
        for key, value in identity.items():
            if old.get(key) != value:
                raise DatasetDirError(
                    f"{out} holds a {old.get('kind')} set made with other settings ({key}: "
                    f"{_short(old.get(key))} there, {_short(value)} now): choose another --out")
        return manifest
    strays = [n for n in names if (out / n).exists()]
    if strays:
        raise DatasetDirError(f"{out} holds {strays[0]} but no {MANIFEST}: not a folder this "
                              "command made; choose another --out")
    manifest = {"format": FORMAT, "format_version": FORMAT_VERSION, "kind": identity["kind"],
                "identity": identity, "outside_training_ranges": domain_gap(domain),
                "made_by": _made_by(argv), "runs": []}
    _write_json(path, manifest)
    return manifest


def _short(value) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _render_folder(out: Path, kind: str, names: list[str], fens: dict[str, str] | None,
                   width: int, height: int, seed: int, domain: RealDomain,
                   progress: bool, manifest: dict, on_image: Callable[[str], None] | None,
                   all_names: list[str]) -> RenderReport:
    t0 = time.perf_counter()
    todo = [n for n in names if not png_complete(out / n, width, height)]
    report = RenderReport(out, kind, len(names), 0, len(names) - len(todo), 0.0)
    record = None
    bar = _Progress(len(names), len(names) - len(todo), progress and bool(todo), kind)
    renderer = RealSetRenderer(kind, width, height, seed, domain) if todo else None
    try:
        if renderer is not None:
            record = renderer.camera_record()
        for name in todo:
            t = time.perf_counter()
            bgr = renderer.photo(name, None if fens is None else fens[name])
            _write_atomic(out / name, encode_png(bgr))
            report.render_seconds += time.perf_counter() - t
            report.made += 1
            report.names.append(name)
            _write_cameras(out, record, all_names, width, height)
            bar.update(name)
            if on_image is not None:
                on_image(name)
    finally:
        bar.close()
        if renderer is not None:
            renderer.close()
    if record is None and not (out / CAMERAS).exists() and report.skipped:
        with RealSetRenderer(kind, width, height, seed, domain) as r:
            record = r.camera_record()
    if record is not None:
        _write_cameras(out, record, all_names, width, height)
    report.seconds = time.perf_counter() - t0
    manifest.setdefault("runs", []).append({
        "requested": report.requested, "made": report.made, "skipped": report.skipped,
        "seconds": round(report.seconds, 2), "render_seconds": round(report.render_seconds, 2),
        "finished": datetime.now(timezone.utc).isoformat(timespec="seconds")})
    manifest["present"] = sum(png_complete(out / n, width, height) for n in all_names)
    manifest["total"] = len(all_names)
    manifest["complete"] = manifest["present"] == len(all_names)
    _write_json(out / MANIFEST, manifest)
    return report


def _write_cameras(out: Path, record: dict | None, all_names: list[str], width: int,
                   height: int) -> None:
    """Write ``cameras.json``: the camera record of every complete photo of the folder.

    The camera is fixed for a set, so every photo's record is the same one.
    """
    if record is None:
        return
    present = [n for n in all_names if png_complete(out / n, width, height)]
    _write_json(out / CAMERAS, {n: record for n in present})


def render_piece_square(out: str | os.PathLike, *, width: int = config.CAMERA_WIDTH,
                        height: int = config.CAMERA_HEIGHT, seed: int = 0,
                        images: str | Sequence[str] | None = None, progress: bool = True,
                        domain: RealDomain = REAL_DOMAIN, argv: Sequence[str] | None = None,
                        on_image: Callable[[str], None] | None = None) -> RenderReport:
    """Render the piece-square set (or some of its photos) into a folder; resumable.

    Args:
        out: The folder (created; a folder this function made before is completed).
        width, height: Image size (px; default the ZED2's HD1080).
        seed: Seed of the sensor noise.
        images: Names and glob patterns to render (:func:`select_names`); default all 160.
        progress: Show a progress bar.
        domain: The look (default :data:`REAL_DOMAIN`).
        argv: The command line, recorded in the manifest.
        on_image: Called with each photo's name after it is written.

    Raises:
        RealSetError: Bad size or image names.
        twin.datagen.errors.DatasetDirError: A folder holding something else or a set made with
            other settings.
    """
    _check_size(width, height)
    all_names = protocol.all_image_names()
    names = select_names(all_names, images)
    folder = Path(out)
    manifest = _prepare_folder(folder, _identity("piece-square", width, height, seed, domain),
                               argv, all_names, domain)
    return _render_folder(folder, "piece-square", names, None, width, height, seed, domain,
                          progress, manifest, on_image, all_names)


def render_game_set(out: str | os.PathLike, pgn: str | os.PathLike, games: Sequence[int], *,
                    width: int = config.CAMERA_WIDTH, height: int = config.CAMERA_HEIGHT,
                    seed: int = 0, images: str | Sequence[str] | None = None,
                    progress: bool = True, domain: RealDomain = REAL_DOMAIN,
                    argv: Sequence[str] | None = None,
                    on_image: Callable[[str], None] | None = None) -> RenderReport:
    """Render the game set G of chosen games of a PGN file into a folder; resumable.

    Writes ``positions.json`` (image name -> FEN of every position of the games) first, then the
    photos ``g{game}_p{ply:03d}.png``.

    Raises:
        twin.datagen.errors.PgnError: See :func:`game_positions`.
        RealSetError, twin.datagen.errors.DatasetDirError: See :func:`render_piece_square`.
    """
    _check_size(width, height)
    path = Path(pgn).expanduser()
    positions = game_positions(path, games)
    all_names = list(positions)
    names = select_names(all_names, images)
    folder = Path(out)
    extra = {"pgn": str(path.resolve()), "pgn_sha256": sha256_file(path),
             "games": [int(g) for g in dict.fromkeys(games)]}
    manifest = _prepare_folder(folder, _identity("game", width, height, seed, domain, extra),
                               argv, all_names, domain)
    _write_json(folder / POSITIONS, positions)
    return _render_folder(folder, "game", names, positions, width, height, seed, domain,
                          progress, manifest, on_image, all_names)


def _check_size(width: int, height: int) -> None:
    if width < 64 or height < 36:
        raise RealSetError(f"image size {width}x{height} is too small (at least 64x36)")
    if width > 8192 or height > 8192:
        raise RealSetError(f"image size {width}x{height} is too large (at most 8192 per side)")
