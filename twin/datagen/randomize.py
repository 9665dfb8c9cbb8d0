"""The randomized parameters of one image, drawn from a seeded generator (no MuJoCo here).

:func:`draw_params` draws, in a fixed order, everything that varies from image to image:
the board pose, each piece's offset and turn, the lights, the materials of the board, pieces,
table and wall, the distractor objects, the camera request, the sensor effects and (where the
ranges ask for them, drawn last so that the other draws stay as they were) the square size of
the board in a person's photo (:mod:`twin.datagen.board_size`), the piece set's proportions (:mod:`twin.datagen.piece_stretch`),
the captured pieces standing beside the board (:mod:`twin.datagen.captured`) and the creases
of a folded board (:mod:`twin.datagen.folds`). The ranges
(:class:`Ranges`) default to a real table in a lab; the parameters are recorded in each image's
labels (:func:`params_to_json`).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field

import chess
import numpy as np

from twin import config
from twin.datagen.board_size import draw_square_size, make_room
from twin.datagen.captured import CapturedParams, draw_captured
from twin.datagen.folds import FoldParams, draw_folds
from twin.datagen.photo_camera import photo_pose
from twin.datagen.proportions import draw_proportions
from twin.scenes.sensor import NOISE_MARGIN

#: Distractor slots in the scene: one primitive kind each (see :mod:`twin.datagen.props`).
DISTRACTOR_KINDS = ("box", "cylinder", "sphere", "capsule", "box", "cylinder")
#: Table and wall looks (see :mod:`twin.datagen.props`): a material name per look.
TABLE_LOOKS = ("plain", "wood", "speckle", "fabric")
WALL_LOOKS = ("plain", "speckle")
#: Lights of the scene that the generator drives (added by :func:`twin.scenes.builder.build_spec`,
#: set by :class:`twin.scenes.lights.SceneLights`).
LIGHTS = ("key", "fill", "ceiling")

# Colour palettes (linear RGB in [0, 1]).
WHITE_PIECES = {"ivory": (0.93, 0.87, 0.74), "boxwood": (0.86, 0.72, 0.50),
                 "maple": (0.95, 0.88, 0.72), "white_plastic": (0.94, 0.94, 0.92)}
BLACK_PIECES = {"ebony": (0.08, 0.06, 0.05), "rosewood": (0.22, 0.12, 0.07),
                 "walnut": (0.30, 0.19, 0.11), "black_plastic": (0.06, 0.06, 0.07)}
#: The wide domain's further piece sets: club plastic in cream and glossy black, ebonised wood.
WIDE_WHITE_PIECES = {**WHITE_PIECES, "cream_plastic": (0.90, 0.82, 0.62),
                      "glossy_ivory_plastic": (0.95, 0.91, 0.80)}
WIDE_BLACK_PIECES = {**BLACK_PIECES, "glossy_black_plastic": (0.03, 0.03, 0.03),
                      "ebonised": (0.05, 0.04, 0.04)}
TABLE_COLOURS = ((0.86, 0.86, 0.84), (0.72, 0.72, 0.72), (0.80, 0.75, 0.65), (0.38, 0.39, 0.41),
                  (0.62, 0.47, 0.32), (0.55, 0.58, 0.60))
WALL_COLOURS = ((0.92, 0.92, 0.90), (0.85, 0.85, 0.82), (0.72, 0.74, 0.76), (0.78, 0.82, 0.86),
                 (0.86, 0.80, 0.70))


@dataclass(frozen=True)
class Ranges:
    """The ranges of the randomization (defaults: a lab table under room and desk lights).

    Attributes:
        board_shift: Largest board offset from its nominal pose per axis (m).
        board_yaw_deg: Largest board turn (deg).
        piece_offset: Largest in-square offset of a piece per axis (m), further limited so that
            the base stays 2 mm inside its square.
        knight_facing_share: Share of knights turned only a little from facing the opponent.
        knight_facing_deg: How far those knights turn (deg); all other pieces turn freely.
        camera_shift: Largest camera displacement per world axis (m).
        camera_turn_deg: Largest camera rotation about each world axis (deg).
        side_view_share: Share of images taken from the side views (half left, half right).
        kelvin: Colour temperature range of the lights (K).
        key_intensity, fill_intensity, ceiling_intensity: Diffuse intensity ranges.
        fill_share, ceiling_share: How often the fill and ceiling lights are on.
        shadow_share: How often the key light casts shadows.
        key_cutoff_deg: Cone half-angle range of the key spot light (deg).
        ambient: Range of the ambient light.
        max_distractors: Largest number of distractor objects on the table.
        exposure_stops: Exposure error range (stops) around the auto exposure.
        gamma: Gamma range of the sensor's response.
        white_balance: Largest white-balance error per channel (fraction), after the auto
            white balance.
        blur_sigma: Range of the optics' Gaussian blur (px at 1920 x 1080; scaled with width).
        noise_sigma: Range of the sensor noise (8-bit levels).
        jpeg_quality: Range of the JPEG quality.
        domain: The preset the ranges come from (:mod:`twin.datagen.domains`).
        photo_share: Share of images taken by a person's free camera instead of the robot's
            (:mod:`twin.datagen.photo_camera`; 0: every image from the hand camera).
        photo_elevation_deg, photo_distance, photo_hfov_deg, photo_aim, photo_roll_deg: The
            free camera's elevation, distance (m), horizontal field of view, aim offset from the
            board centre (m) and roll.
        board_looks: The board prints to choose from (:data:`twin.datagen.props.BOARD_LOOKS`;
            ``printed`` is the robot's board).
        board_specular, board_shininess: Ranges of the board's gloss.
        wide_piece_sets: Whether the piece sets include the wide domain's
            (:data:`WIDE_WHITE_PIECES`, :data:`WIDE_BLACK_PIECES`).
        sharpen: Range of a phone's sharpening (unsharp-mask amount; 0: none).
        downscale: Range of a phone's downscaling (the image shrunk by it and brought back to
            its size; 1: none).
        captured_share: Share of images in which the position's captured pieces stand beside
            the board (:mod:`twin.datagen.captured`; 0: none ever).
        piece_width_scale, piece_height_scale: Ranges of a piece set's width and height as a
            share of the robot's set (:mod:`twin.datagen.piece_stretch`; (1, 1): its own).
        fold_share: Share of images whose board shows the creases of its folds
            (:mod:`twin.datagen.folds`; 0: never).
        square_size: Range of the square size (m) of the board in a person's photo: the whole
            print (border and markers too), the pieces and the distance of the captured ones
            scale with it; the robot's own views keep its 50 mm board.
    """

    board_shift: float = 0.02
    board_yaw_deg: float = 3.0
    piece_offset: float = 0.008
    knight_facing_share: float = 0.5
    knight_facing_deg: float = 25.0
    camera_shift: float = 0.03
    camera_turn_deg: float = 3.0
    side_view_share: float = 0.15
    kelvin: tuple[float, float] = (3000.0, 6500.0)
    key_intensity: tuple[float, float] = (0.40, 0.85)
    fill_intensity: tuple[float, float] = (0.10, 0.40)
    ceiling_intensity: tuple[float, float] = (0.10, 0.35)
    fill_share: float = 0.75
    ceiling_share: float = 0.7
    shadow_share: float = 0.85
    key_cutoff_deg: tuple[float, float] = (25.0, 45.0)
    ambient: tuple[float, float] = (0.08, 0.28)
    max_distractors: int = 4
    exposure_stops: tuple[float, float] = (-0.5, 0.4)
    gamma: tuple[float, float] = (0.9, 1.1)
    white_balance: float = 0.05
    blur_sigma: tuple[float, float] = (0.4, 1.3)
    noise_sigma: tuple[float, float] = (1.0, 4.0)
    jpeg_quality: tuple[int, int] = (75, 96)
    domain: str = "robot"
    photo_share: float = 0.0
    photo_elevation_deg: tuple[float, float] = (20.0, 90.0)
    photo_distance: tuple[float, float] = (0.45, 1.0)
    photo_hfov_deg: tuple[float, float] = (60.0, 75.0)
    photo_aim: float = 0.04
    photo_roll_deg: float = 8.0
    board_looks: tuple[str, ...] = ("printed",)
    board_specular: tuple[float, float] = (0.05, 0.35)
    board_shininess: tuple[float, float] = (0.1, 0.6)
    wide_piece_sets: bool = False
    sharpen: tuple[float, float] = (0.0, 0.0)
    downscale: tuple[float, float] = (1.0, 1.0)
    captured_share: float = 0.0
    piece_width_scale: tuple[float, float] = (1.0, 1.0)
    piece_height_scale: tuple[float, float] = (1.0, 1.0)
    fold_share: float = 0.0
    square_size: tuple[float, float] = (config.SQUARE_SIZE, config.SQUARE_SIZE)


@dataclass
class LightParams:
    """One light: whether it is on, where, its colour and its shadows."""

    name: str
    active: bool
    directional: bool
    pos: list[float]
    dir: list[float]
    kelvin: float
    intensity: float
    diffuse: list[float]
    specular: list[float]
    castshadow: bool
    cutoff_deg: float
    exponent: float


@dataclass
class MaterialParams:
    """A material's colour (multiplying its texture, if any), specular and shininess."""

    look: str
    rgba: list[float]
    specular: float
    shininess: float


@dataclass
class DistractorParams:
    """One distractor slot: a primitive of a fixed kind, on the table or parked."""

    kind: str
    active: bool
    size: list[float]
    pos: list[float]
    yaw: float
    rgba: list[float]


@dataclass
class CameraRequest:
    """Where the hand camera should be: a robot view plus a small world-frame shift and turn.

    :mod:`twin.kinematics.camera_rig` turns it into arm joint angles; the labels hold the camera
    pose that results. View ``photo`` is a person's free camera instead
    (:func:`twin.datagen.photo_camera.photo_pose`, in ``photo``); the arm is then hidden.
    """

    view: str
    shift: list[float]
    turn: list[float]
    photo: dict | None = None


@dataclass
class SensorParams:
    """The sensor effects applied to the rendered image (:class:`twin.scenes.sensor.Sensor`).

    ``auto_gains`` (R, G, B) are not drawn: the sensor's automatic exposure and white balance
    set them from the rendered image (``exposure_stops`` and ``white_balance`` are the errors
    on top), and they are recorded here.
    """

    exposure_stops: float
    gamma: float
    white_balance: list[float]
    blur_sigma: float
    noise_sigma: float
    noise_shift: list[int]
    jpeg_quality: int
    auto_gains: list[float] | None = None
    sharpen: float = 0.0
    downscale: float = 1.0


@dataclass
class SampleParams:
    """Everything randomized for one image.

    Attributes:
        board_pose: (x, y, yaw) of the board (m, m, rad); its height is the nominal one.
        offsets: Square name -> in-square offset (dx, dy) of its piece (board frame, m).
        yaws: Square name -> the piece's turn from facing the opponent (rad).
        lights: The scene's lights.
        ambient: Ambient light level (grey).
        materials: ``board``, ``piece_white``, ``piece_black``, ``table``, ``wall``.
        distractors: The distractor slots.
        camera: The camera request (possibly redrawn, see ``camera_draws``).
        camera_draws: How many camera requests were drawn until the board was in view.
        sensor: Sensor effects.
        domain: The ranges' preset (:mod:`twin.datagen.domains`).
        captured: The captured pieces standing beside the board (none in most presets).
        piece_scale: Piece name -> [width, height] scale of the set's shapes (empty: the
            robot's set as built).
        folds: The creases the board shows (none on a flat board).
        square_size: The board's square size (m); :meth:`board_scale` is its share of the
            robot's.
    """

    board_pose: list[float]
    offsets: dict[str, list[float]]
    yaws: dict[str, float]
    lights: list[LightParams]
    ambient: float
    materials: dict[str, MaterialParams]
    distractors: list[DistractorParams]
    camera: CameraRequest
    sensor: SensorParams
    camera_draws: int = 1
    domain: str = "robot"
    captured: list[CapturedParams] = field(default_factory=list)
    piece_scale: dict[str, list[float]] = field(default_factory=dict)
    folds: list[FoldParams] = field(default_factory=list)
    square_size: float = config.SQUARE_SIZE

    def pose(self) -> config.BoardPose:
        """Return the board pose as a :class:`twin.config.BoardPose`."""
        x, y, yaw = self.board_pose
        return config.BoardPose(x=x, y=y, yaw=yaw)

    def board_scale(self) -> float:
        """Return the board's size as a share of the robot's (1: its 50 mm squares)."""
        return self.square_size / config.SQUARE_SIZE


def kelvin_to_rgb(kelvin: float) -> np.ndarray:
    """Return the RGB colour (max channel 1) of a black body at a temperature (1000-40000 K).

    Tanner Helland's fit of the CIE data, good to a few percent in this range.
    """
    t = np.clip(kelvin, 1000.0, 40000.0) / 100.0
    r = 255.0 if t <= 66 else 329.698727446 * (t - 60) ** -0.1332047592
    g = (99.4708025861 * math.log(t) - 161.1195681661 if t <= 66
         else 288.1221695283 * (t - 60) ** -0.0755148492)
    b = 255.0 if t >= 66 else (0.0 if t <= 19 else 138.5177312231 * math.log(t - 10) - 305.0447721307)
    rgb = np.clip(np.array([r, g, b]) / 255.0, 0.0, 1.0)
    return rgb / rgb.max()


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _draw_board_pose(rng: np.random.Generator, r: Ranges) -> list[float]:
    nominal = config.BoardPose()
    return [nominal.x + _u(rng, -r.board_shift, r.board_shift),
            nominal.y + _u(rng, -r.board_shift, r.board_shift),
            nominal.yaw + math.radians(_u(rng, -r.board_yaw_deg, r.board_yaw_deg))]


def _draw_pieces(rng: np.random.Generator, board: chess.Board,
                 r: Ranges) -> tuple[dict[str, list[float]], dict[str, float]]:
    offsets, yaws = {}, {}
    for square, piece in sorted(board.piece_map().items()):
        base = config.PIECE_DIMENSIONS[piece.piece_type][1]
        limit = max(0.0, min(r.piece_offset, (config.SQUARE_SIZE - base) / 2 - 0.002))
        name = chess.square_name(square)
        offsets[name] = [_u(rng, -limit, limit), _u(rng, -limit, limit)]
        facing = piece.piece_type == chess.KNIGHT and rng.random() < r.knight_facing_share
        span = math.radians(r.knight_facing_deg) if facing else math.pi
        yaws[name] = _u(rng, -span, span)
    return offsets, yaws


def _light_from(rng: np.random.Generator, name: str, target: np.ndarray, elevation: tuple,
                distance: tuple, intensity: tuple, r: Ranges, cutoff: tuple = (45.0, 75.0),
                directional: float = 0.3) -> LightParams:
    azimuth = _u(rng, 0.0, 2 * math.pi)
    el = math.radians(_u(rng, *elevation))
    d = _u(rng, *distance)
    pos = target + d * np.array([math.cos(el) * math.cos(azimuth),
                                 math.cos(el) * math.sin(azimuth), math.sin(el)])
    direction = (target - pos) / np.linalg.norm(target - pos)
    kelvin = _u(rng, *r.kelvin)
    level = _u(rng, *intensity)
    colour = kelvin_to_rgb(kelvin)
    return LightParams(name=name, active=True, directional=bool(rng.random() < directional),
                       pos=pos.tolist(), dir=direction.tolist(), kelvin=kelvin, intensity=level,
                       diffuse=(level * colour).tolist(),
                       specular=(_u(rng, 0.1, 0.3) * colour).tolist(), castshadow=False,
                       cutoff_deg=_u(rng, *cutoff), exponent=_u(rng, 1.0, 8.0))


def _draw_lights(rng: np.random.Generator, centre: np.ndarray, r: Ranges) -> list[LightParams]:
    aim = lambda spread: centre + np.array([_u(rng, -spread, spread), _u(rng, -spread, spread), 0.0])  # noqa: E731
    # The key light is a spot whose cone holds the board: a tight shadow map stays sharp.
    key = _light_from(rng, "key", aim(0.15), (35.0, 75.0), (1.2, 2.2), r.key_intensity, r,
                      cutoff=r.key_cutoff_deg, directional=0.0)
    key.castshadow = bool(rng.random() < r.shadow_share)
    fill = _light_from(rng, "fill", aim(0.3), (20.0, 60.0), (1.0, 2.0), r.fill_intensity, r)
    fill.active = bool(rng.random() < r.fill_share)
    ceiling = _light_from(rng, "ceiling", aim(0.5), (70.0, 90.0), (1.8, 2.6), r.ceiling_intensity, r)
    ceiling.active = bool(rng.random() < r.ceiling_share)
    return [key, fill, ceiling]


def _jitter(rng: np.random.Generator, rgb, spread: float) -> list[float]:
    """Vary a colour's brightness by up to ``spread`` and its hue a third as much."""
    level = rng.uniform(1 - spread, 1 + spread)
    tint = rng.uniform(1 - spread / 3, 1 + spread / 3, size=3)
    return np.clip(np.asarray(rgb) * level * tint, 0.0, 1.0).tolist() + [1.0]


def _piece_material(rng: np.random.Generator, palette: dict) -> MaterialParams:
    names = sorted(palette)
    look = names[int(rng.integers(len(names)))]
    plastic = look.endswith("plastic")
    glossy = look.startswith("glossy")
    spec = _u(rng, 0.6, 0.95) if glossy else _u(rng, 0.35, 0.6) if plastic else _u(rng, 0.15, 0.4)
    shine = _u(rng, 0.75, 0.95) if glossy else _u(rng, 0.5, 0.8) if plastic else _u(rng, 0.2, 0.55)
    return MaterialParams(look, _jitter(rng, palette[look], 0.08), spec, shine)


def _draw_materials(rng: np.random.Generator, r: Ranges) -> dict[str, MaterialParams]:
    brightness = _u(rng, 0.78, 1.05)
    tint = np.array([1.0, _u(rng, 0.88, 1.0), _u(rng, 0.72, 0.95)]) * brightness
    board = MaterialParams("printed", [*np.clip(tint, 0, 1).tolist(), 1.0],
                           _u(rng, *r.board_specular), _u(rng, *r.board_shininess))
    if len(r.board_looks) > 1:  # drawn only then: the robot's draws stay as they were
        board.look = r.board_looks[int(rng.integers(len(r.board_looks)))]
    white = _piece_material(rng, WIDE_WHITE_PIECES if r.wide_piece_sets else WHITE_PIECES)
    black = _piece_material(rng, WIDE_BLACK_PIECES if r.wide_piece_sets else BLACK_PIECES)
    table_look = TABLE_LOOKS[int(rng.integers(len(TABLE_LOOKS)))]
    colour = TABLE_COLOURS[int(rng.integers(len(TABLE_COLOURS)))]
    table = MaterialParams(table_look, _jitter(rng, colour, 0.12), _u(rng, 0.02, 0.3),
                           _u(rng, 0.05, 0.4))
    wall_look = WALL_LOOKS[int(rng.integers(len(WALL_LOOKS)))]
    colour = WALL_COLOURS[int(rng.integers(len(WALL_COLOURS)))]
    wall = MaterialParams(wall_look, _jitter(rng, colour, 0.06), 0.02, 0.05)
    return {"board": board, "piece_white": white, "piece_black": black, "table": table,
            "wall": wall}


def _distractor_size(rng: np.random.Generator, kind: str) -> list[float]:
    if kind == "box":
        return [_u(rng, 0.015, 0.06), _u(rng, 0.015, 0.06), _u(rng, 0.01, 0.05)]
    if kind == "cylinder":
        return [_u(rng, 0.015, 0.045), _u(rng, 0.02, 0.08), 0.0]
    if kind == "sphere":
        return [_u(rng, 0.015, 0.045), 0.0, 0.0]
    return [_u(rng, 0.006, 0.02), _u(rng, 0.03, 0.08), 0.0]  # capsule, lying on the table


def _distractor_place(rng: np.random.Generator, reach: float) -> list[float]:
    """A point on the table left of, right of or behind the board, clear of the capture box."""
    region = int(rng.integers(3))
    if region == 0:  # left
        return [_u(rng, -0.72, -0.30 - reach), _u(rng, 0.12, 0.88)]
    if region == 1:  # right, beyond the capture box
        return [_u(rng, 0.30 + reach, 0.72), _u(rng, 0.48 + reach, 0.88)]
    return [_u(rng, -0.55, 0.55), _u(rng, 0.70 + reach, 0.90)]  # behind


def _draw_distractors(rng: np.random.Generator, r: Ranges) -> list[DistractorParams]:
    count = int(rng.integers(r.max_distractors + 1))
    active = set(rng.choice(len(DISTRACTOR_KINDS), size=count, replace=False).tolist())
    out = []
    for i, kind in enumerate(DISTRACTOR_KINDS):
        size = _distractor_size(rng, kind)
        reach = max(size[0], size[1]) if kind in ("box", "capsule") else size[0]
        x, y = _distractor_place(rng, reach)
        height = {"box": size[2], "cylinder": size[1], "sphere": size[0], "capsule": size[0]}[kind]
        hue_rgb = rng.uniform(0.1, 0.9, size=3)
        out.append(DistractorParams(kind, i in active, size, [x, y, height], _u(rng, 0, 2 * math.pi),
                                    [*hue_rgb.tolist(), 1.0]))
    return out


def draw_camera(rng: np.random.Generator, r: Ranges, centre: np.ndarray | None = None,
                aspect: float = 16 / 9) -> CameraRequest:
    """Draw a camera request: mostly the ready view, now and then a side view; jittered.

    With ``r.photo_share`` > 0, that share of the requests is a person's photo from anywhere
    around the board (``centre``, the board's top centre; ``aspect``, the image's width over
    height).
    """
    if r.photo_share > 0 and rng.random() < r.photo_share:
        if centre is None:
            nominal = config.BoardPose()
            centre = np.array([nominal.x, nominal.y, nominal.z])
        photo = photo_pose(rng, centre, elevation_deg=r.photo_elevation_deg,
                           distance=r.photo_distance, hfov_deg=r.photo_hfov_deg, aim=r.photo_aim,
                           roll_deg=r.photo_roll_deg, aspect=aspect)
        return CameraRequest("photo", [0.0] * 3, [0.0] * 3, photo)
    u = rng.random()
    view = ("side_left" if u < r.side_view_share / 2 else
            "side_right" if u < r.side_view_share else "ready")
    shift = rng.uniform(-r.camera_shift, r.camera_shift, size=3)
    turn = np.radians(rng.uniform(-r.camera_turn_deg, r.camera_turn_deg, size=3))
    return CameraRequest(view, shift.tolist(), turn.tolist())


def _draw_sensor(rng: np.random.Generator, r: Ranges) -> SensorParams:
    wb = 1.0 + rng.uniform(-r.white_balance, r.white_balance, size=3)
    sensor = SensorParams(exposure_stops=_u(rng, *r.exposure_stops), gamma=_u(rng, *r.gamma),
                          white_balance=(wb / wb.mean()).tolist(),
                          blur_sigma=_u(rng, *r.blur_sigma), noise_sigma=_u(rng, *r.noise_sigma),
                          noise_shift=rng.integers(0, NOISE_MARGIN, size=2).tolist(),
                          jpeg_quality=int(rng.integers(r.jpeg_quality[0], r.jpeg_quality[1] + 1)))
    # A phone's processing, drawn only where its range is open (the robot's draws stay as
    # they were).
    if r.sharpen[1] > 0:
        sensor.sharpen = _u(rng, *r.sharpen)
    if r.downscale[0] < 1:
        sensor.downscale = _u(rng, *r.downscale)
    return sensor


def draw_params(rng: np.random.Generator, board: chess.Board, ranges: Ranges = Ranges(),
                aspect: float = 16 / 9) -> SampleParams:
    """Draw every randomized parameter of one image, in a fixed order.

    Args:
        rng: The image's generator (seeded from the data set seed and the image index).
        board: The position shown.
        ranges: The ranges to draw from.
        aspect: The image's width over height (a photo camera's field of view).
    """
    board_pose = _draw_board_pose(rng, ranges)
    offsets, yaws = _draw_pieces(rng, board, ranges)
    centre = np.array([board_pose[0], board_pose[1], config.BoardPose().z])
    lights = _draw_lights(rng, centre, ranges)
    ambient = _u(rng, *ranges.ambient)
    materials = _draw_materials(rng, ranges)
    distractors = _draw_distractors(rng, ranges)
    camera = draw_camera(rng, ranges, centre, aspect)
    sensor = _draw_sensor(rng, ranges)
    square = draw_square_size(rng, ranges.square_size, camera.view)
    board_scale = square / config.SQUARE_SIZE
    make_room(distractors, board_pose, board_scale)
    scale = draw_proportions(rng, ranges.piece_width_scale, ranges.piece_height_scale)
    widest = max((w for w, _ in scale.values()), default=1.0)
    captured = draw_captured(rng, board, board_pose, ranges.captured_share,
                             widest * board_scale, board_scale)
    folds = draw_folds(rng, ranges.fold_share, materials["board"].look)
    return SampleParams(board_pose, offsets, yaws, lights, ambient, materials, distractors,
                        camera, sensor, domain=ranges.domain, captured=captured,
                        piece_scale=scale, folds=folds, square_size=square)


def params_to_json(params: SampleParams) -> str:
    """Return the parameters as compact JSON (recorded in the labels)."""
    return json.dumps(asdict(params), separators=(",", ":"))
