"""The fixed look of the real sets rendered in the twin, and how far it lies from the training set.

A fine-tuning set is only worth something if it differs from the synthetic training set, as
real photos do. Every photo of a rendered real set (:mod:`twin.datagen.real_set`) is rendered in
one fixed domain, :data:`REAL_DOMAIN` (one physical board, photographed again and again under
the same lamps), chosen outside the synthetic generator's :class:`~twin.datagen.randomize.Ranges`:
a cool blue-grey glossy board, pale grey-blue and red-mahogany lacquered pieces, a green baize
table, a low warm (2,600 K) key lamp from the side with a cool (9,000 K) window fill and little
ambient light, and a softer, noisier camera with a stronger white-balance error, a steeper
response and vignetting, stored losslessly (the synthetic images are always JPEG).
:func:`domain_gap` lists every parameter outside the training ranges; the manifest records it.
The camera is the robot's hand camera in the recognition ("ready") pose with a small fixed
offset, as the real robot takes its photos from one pose.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

from twin import config
from twin.datagen.errors import RealSetError
from twin.datagen.randomize import (DISTRACTOR_KINDS, LIGHTS, TABLE_LOOKS, WALL_LOOKS,
                                    CameraRequest, DistractorParams, LightParams, MaterialParams,
                                    Ranges, SampleParams, SensorParams, kelvin_to_rgb)

__all__ = ["RECOGNITION_VIEW", "RealDomain", "REAL_DOMAIN", "domain_gap"]

#: The robot view of every photo: the pose the robot recognizes positions from (SPEC, "Camera").
RECOGNITION_VIEW = "ready"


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
    palette("white_rgb", domain.white_rgb, rz.WHITE_PIECES.values(), 0.08,
            "ivory, boxwood, maple, white plastic, +-8 %")
    palette("black_rgb", domain.black_rgb, rz.BLACK_PIECES.values(), 0.08,
            "ebony, rosewood, walnut, black plastic, +-8 %")
    span("piece_specular", domain.piece_specular, 0.15, 0.6)
    span("piece_shininess", domain.piece_shininess, 0.2, 0.8)
    palette("table_rgb", domain.table_rgb, rz.TABLE_COLOURS, 0.12,
            "lab-table greys, beige and browns, +-12 %")
    palette("wall_rgb", domain.wall_rgb, rz.WALL_COLOURS, 0.06,
            "off-whites, greys, pale blue, beige, +-6 %")
    return gap

