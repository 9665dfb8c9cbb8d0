"""Board localization in the twin: scene -> captures -> markers -> fit -> error against the truth.

The real robot (SPEC, "Board and markers") moves its hand camera to the high, vertical "hover"
view, takes several captures, estimates each ArUco marker's position from the camera intrinsics
and the camera pose it believes (forward kinematics and its hand-eye calibration), averages the
positions over the captures and fits the 8 x 8 grid to them. This module does the same on a
MuJoCo scene and measures the result against the simulator's ground truth:

* :class:`CameraSettings`: the sensor model of a capture. Every capture is rendered anew, with a
  small random change of each light's intensity and fresh Gaussian sensor noise, so that K
  captures differ and averaging them means something. An auto-exposure step scales the scene's
  lights (MuJoCo's shading is linear in them, so this is the camera's exposure) until the
  brightest surfaces no longer clip: clipped white around the markers biases their sub-pixel
  edges inwards, which makes every marker look farther away and the board centimetres lower.
* :class:`HandEyeError` and ``corner_noise_px``: a hand-eye calibration error (the believed camera
  pose is off by a rigid transform in the optical frame) and extra noise on the detected marker
  corners, to show how localization error grows with them.
* :func:`localize_in_scene`: the whole pipeline, with the per-square error of the fit against the
  board pose in MuJoCo's data (:func:`true_board_pose`).
* :func:`view_geometry`: the fitted board projected into any view of the scene (the ready view,
  the side views), through :func:`twin.perception.projection.board_geometry_in_view`, the one
  image-space board geometry that recognition crops use.

Failures are typed (:mod:`twin.errors`): :class:`~twin.errors.MarkersNotFoundError` when fewer
than four markers are seen, :class:`~twin.errors.InconsistentMarkersError` when the markers do not
fit the known board, :class:`~twin.errors.BoardNotInViewError` when the view does not contain the
board.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from twin import board_geometry, config
from twin.perception import localize as _localize
from twin.perception import markers as _markers
from twin.perception.projection import BoardImageGeometry, board_geometry_in_view

if TYPE_CHECKING:  # MuJoCo and the scene are imported lazily, inside the functions
    from twin.scenes.builder import TwinScene
    from twin.scenes.render import SceneRenderer

#: The view the robot localizes the board from (SPEC: a high, vertical view).
LOCALIZATION_VIEW = "hover"
#: Captures averaged by the real robot (SPEC).
DEFAULT_CAPTURES = 5
#: Largest random shift (m, per axis) and turn (deg) of a randomized board placement.
DEFAULT_MAX_SHIFT = 0.03
DEFAULT_MAX_YAW_DEG = 3.0
#: Auto exposure: the brightest pixels (this percentile of the gray image) are brought to this
#: level, a little below white, so that the white quiet zones of the markers do not clip.
AE_PERCENTILE = 99.9
AE_TARGET = 230.0
#: Size of the preview images auto exposure meters on.
AE_PREVIEW = (480, 270)


# ---------------------------------------------------------------------------------------------
# Sensor model and injected errors
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CameraSettings:
    """How a capture is taken (twin defaults; the paper gives none of these).

    Attributes:
        width: Image width in pixels (default the ZED2's HD1080, as on the robot).
        height: Image height in pixels.
        sensor_noise: Standard deviation of the Gaussian sensor noise, in 8-bit gray levels,
            added to each pixel and channel of each capture (0 for none).
        light_jitter: Relative standard deviation of each light's intensity, drawn anew for
            every capture (0 for none).
        auto_exposure: Meter the view and scale the lights so that the image does not clip
            (see :func:`auto_exposure`); if False, ``exposure`` is used as it is.
        exposure: The exposure (scale of every light) when ``auto_exposure`` is False.
    """

    width: int = config.CAMERA_WIDTH
    height: int = config.CAMERA_HEIGHT
    sensor_noise: float = 2.0
    light_jitter: float = 0.02
    auto_exposure: bool = True
    exposure: float = 1.0


@dataclass(frozen=True)
class HandEyeError:
    """A hand-eye calibration error: the believed camera pose is ``T_world_cam @ dT``.

    Attributes:
        translation_m: (3,) translation of ``dT`` in the optical frame, metres.
        rotation_deg: (3,) rotation vector of ``dT`` in the optical frame, degrees.
    """

    translation_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @classmethod
    def random(
        cls, translation_mm: float, rotation_deg: float, rng: np.random.Generator
    ) -> "HandEyeError":
        """Return an error of given magnitudes in random directions.

        Args:
            translation_mm: Length of the translation error in millimetres.
            rotation_deg: Angle of the rotation error in degrees.
            rng: Random generator for the two directions (uniform on the sphere).
        """
        t_dir = _unit(rng.standard_normal(3))
        r_dir = _unit(rng.standard_normal(3))
        return cls(
            translation_m=tuple(float(v) for v in t_dir * translation_mm * 1e-3),
            rotation_deg=tuple(float(v) for v in r_dir * rotation_deg),
        )

    @property
    def translation_mm(self) -> float:
        """Length of the translation error in millimetres."""
        return float(np.linalg.norm(self.translation_m) * 1e3)

    @property
    def angle_deg(self) -> float:
        """Angle of the rotation error in degrees."""
        return float(np.linalg.norm(self.rotation_deg))

    def apply(self, T_world_cam: np.ndarray) -> np.ndarray:
        """Return the camera pose the localizer believes (the true pose with this error)."""
        if not any(self.translation_m) and not any(self.rotation_deg):
            return np.asarray(T_world_cam, dtype=float).copy()
        return _localize.inject_hand_eye_error(
            T_world_cam, np.asarray(self.translation_m), np.asarray(self.rotation_deg)
        )

    def to_dict(self) -> dict[str, Any]:
        """Return the error as plain numbers (mm and degrees)."""
        return {
            "translation_mm": self.translation_mm,
            "rotation_deg": self.angle_deg,
            "translation_vector_mm": [v * 1e3 for v in self.translation_m],
            "rotation_vector_deg": list(self.rotation_deg),
        }


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else np.array([1.0, 0.0, 0.0])


def add_sensor_noise(image: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    """Return a uint8 image with Gaussian noise of ``sigma`` gray levels (rounded, clipped)."""
    if sigma <= 0:
        return image
    noisy = image.astype(np.float32) + rng.standard_normal(image.shape, dtype=np.float32) * sigma
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8)


# ---------------------------------------------------------------------------------------------
# The scene: ground truth, arm pose, lights
# ---------------------------------------------------------------------------------------------
def true_board_pose(scene: "TwinScene") -> config.BoardPose:
    """Return the board's pose as MuJoCo has it (the ground truth of localization).

    x, y and yaw come from the ``board`` body's frame in the data, z from the top face of the
    ``board`` geom.
    """
    body = scene.data.body("board")
    R = body.xmat.reshape(3, 3)
    top = float(scene.data.geom("board").xpos[2] + scene.model.geom("board").size[2])
    return config.BoardPose(
        x=float(body.xpos[0]),
        y=float(body.xpos[1]),
        yaw=float(math.atan2(R[1, 0], R[0, 0])),
        z=top,
    )


def set_arm_pose(scene: "TwinScene", view: str) -> None:
    """Put the arm in a robot view's pose (joints and their position targets) and update the data.

    The fixed view cameras do not move with the arm; this puts the arm where the real robot's
    arm is when it takes that view, so that its geometry and shadow appear as they would.

    Raises:
        twin.errors.UnknownViewError: For a name that is not a robot view.
    """
    import mujoco

    from twin.scenes import robot, views
    from twin.scenes.builder import PANDA_PREFIX

    q = views.view_arm_qpos(view, scene.config.panda_path)
    for name, value in zip(robot.ARM_JOINTS, q):
        scene.data.joint(PANDA_PREFIX + name).qpos[0] = value
        scene.data.actuator(PANDA_PREFIX + name.replace("joint", "actuator")).ctrl[0] = value
    mujoco.mj_forward(scene.model, scene.data)


class Lights:
    """A scene's light intensities, remembered once and set as an exposure times per-light factors.

    Covers every light of the model and the headlight (ambient, diffuse and specular terms).

    Args:
        scene: The scene whose model's lights are controlled.
    """

    def __init__(self, scene: "TwinScene"):
        self.model = scene.model
        m = self.model
        self._diffuse = m.light_diffuse.copy()
        self._ambient = m.light_ambient.copy()
        self._specular = m.light_specular.copy()
        h = m.vis.headlight
        self._head = (h.ambient.copy(), h.diffuse.copy(), h.specular.copy())

    @property
    def count(self) -> int:
        """Number of intensity factors :meth:`set` takes: the model's lights and the headlight."""
        return int(self.model.nlight) + 1

    def set(self, exposure: float = 1.0, factors: np.ndarray | None = None) -> None:
        """Scale every light by ``exposure`` and light i by ``factors[i]`` (last: headlight)."""
        f = np.ones(self.count) if factors is None else np.asarray(factors, dtype=float)
        g = exposure * f
        m = self.model
        m.light_diffuse[:] = self._diffuse * g[:-1, None]
        m.light_ambient[:] = self._ambient * g[:-1, None]
        m.light_specular[:] = self._specular * g[:-1, None]
        h = m.vis.headlight
        h.ambient[:] = self._head[0] * g[-1]
        h.diffuse[:] = self._head[1] * g[-1]
        h.specular[:] = self._head[2] * g[-1]

    def restore(self) -> None:
        """Put the remembered intensities back."""
        self.set(1.0)


def randomize_lighting(
    scene: "TwinScene",
    rng: np.random.Generator,
    intensity: tuple[float, float] = (0.6, 1.4),
    direction_deg: float = 15.0,
    position_m: float = 0.15,
) -> None:
    """Change the scene's lights at random (for benchmarks and data): intensity, direction, place.

    Each light's (and the headlight's) intensity is scaled by a factor drawn uniformly from
    ``intensity``, its direction turned by up to ``direction_deg`` and its position moved by up to
    ``position_m`` per axis. Works on the compiled model; no rebuild.
    """
    import mujoco
    from scipy.spatial.transform import Rotation

    m = scene.model
    for i in range(m.nlight):
        f = rng.uniform(*intensity)
        m.light_diffuse[i] *= f
        m.light_specular[i] *= f
        axis = _unit(rng.standard_normal(3))
        turn = Rotation.from_rotvec(axis * math.radians(rng.uniform(0.0, direction_deg)))
        m.light_dir[i] = _unit(turn.apply(m.light_dir[i]))
        m.light_pos[i] += rng.uniform(-position_m, position_m, size=3)
    f = rng.uniform(*intensity)
    h = m.vis.headlight
    h.ambient[:] = h.ambient * f
    h.diffuse[:] = h.diffuse * f
    mujoco.mj_forward(m, scene.data)


def _gray(image: np.ndarray) -> np.ndarray:
    return image[..., 0] * 0.299 + image[..., 1] * 0.587 + image[..., 2] * 0.114


def auto_exposure(
    renderer: "SceneRenderer",
    view: str,
    lights: Lights,
    target: float = AE_TARGET,
    percentile: float = AE_PERCENTILE,
    preview: tuple[int, int] = AE_PREVIEW,
    max_steps: int = 8,
) -> float:
    """Meter a view on small previews and return the exposure that brings its highlights to target.

    Like a camera's auto exposure: while the preview clips, the exposure is cut; once it does not,
    one proportional step (the shading is linear in the lights) sets the ``percentile`` of the
    gray image to ``target``. The exposure is left set on ``lights``.

    Returns:
        The exposure (the scale of every light), between 0.02 and 4.
    """
    exposure = 1.0
    for _ in range(max_steps):
        lights.set(exposure)
        level = float(np.percentile(_gray(renderer.render(view, *preview)), percentile))
        if level >= 254.0:
            new = exposure * 0.6
        else:
            new = exposure * target / max(level, 1.0)
        new = float(np.clip(new, 0.02, 4.0))
        done = abs(new / exposure - 1.0) < 0.02
        exposure = new
        if done:
            break
    lights.set(exposure)
    return exposure


def capture_images(
    renderer: "SceneRenderer",
    view: str,
    count: int,
    camera: CameraSettings,
    rng: np.random.Generator,
    lights: Lights | None = None,
    exposure: float = 1.0,
) -> list[np.ndarray]:
    """Render ``count`` captures of a view, each with its own light flicker and sensor noise.

    Args:
        renderer: The scene's renderer.
        view: The view to render.
        count: Number of captures.
        camera: Size, sensor noise and light jitter.
        rng: Random generator of the flicker and the noise.
        lights: The scene's lights (needed for the light jitter and the exposure).
        exposure: The exposure to capture at.

    Returns:
        The captures, (H, W, 3) uint8 RGB each. The lights are left at ``exposure``.
    """
    images = []
    for _ in range(count):
        if lights is not None:
            factors = None
            if camera.light_jitter > 0:
                factors = 1.0 + camera.light_jitter * rng.standard_normal(lights.count)
                factors = np.clip(factors, 0.5, 1.5)
            lights.set(exposure, factors)
        image = renderer.render(view, camera.width, camera.height)
        images.append(add_sensor_noise(image, camera.sensor_noise, rng))
    if lights is not None:
        lights.set(exposure)
    return images


# ---------------------------------------------------------------------------------------------
# Localization and its error
# ---------------------------------------------------------------------------------------------
def localize_detections(
    detections: Sequence[dict[int, np.ndarray]],
    K: np.ndarray,
    T_world_cam: np.ndarray,
    corner_noise_px: float = 0.0,
    rng: np.random.Generator | None = None,
    expected_pose: config.BoardPose | None = None,
    image_size: tuple[int, int] | None = None,
    **fit_kwargs: float,
) -> _localize.BoardFit:
    """Fit the board to marker detections of K captures (pose per marker, average, fit).

    Args:
        detections: One :func:`twin.perception.markers.detect_markers` result per capture.
        K: 3x3 intrinsic matrix.
        T_world_cam: The camera pose the localizer believes.
        corner_noise_px: Extra Gaussian noise (px) added to every detected corner.
        rng: Random generator of that noise (required when it is positive).
        expected_pose: The board pose the robot expects (its nominal placement). When markers are
            missing and this pose would not be wholly in the image, the view does not contain
            the board: :class:`~twin.errors.BoardNotInViewError`.
        image_size: ``(width, height)`` of the captures, for that check.
        **fit_kwargs: Tolerances of :func:`twin.perception.localize.fit_board`.

    Returns:
        The fit.

    Raises:
        twin.errors.BoardNotInViewError: No marker at all, or the expected board is not in view.
        twin.errors.MarkersNotFoundError: Fewer than four markers in every capture together.
        twin.errors.InconsistentMarkersError: Markers that no flat board of the known size fits.
    """
    if not detections:
        raise ValueError("localize_detections needs at least one capture")
    if corner_noise_px > 0 and rng is None:
        raise ValueError("corner noise needs a random generator")
    captures = []
    for det in detections:
        if corner_noise_px > 0:
            det = _localize.add_pixel_noise(det, corner_noise_px, rng)
        captures.append(_markers.markers_in_world(det, K, T_world_cam))
    averaged = _localize.average_captures(captures)
    missing = [mid for mid in _markers.BOARD_MARKER_IDS if mid not in averaged]
    if missing and averaged and expected_pose is not None and image_size is not None:
        _localize.require_board_in_view(
            expected_pose, K, T_world_cam, int(image_size[0]), int(image_size[1])
        )
    return _localize.fit_board(averaged, **fit_kwargs)


@dataclass(frozen=True)
class SquareErrors:
    """Error of a fitted board against the true one, over the 64 square centres.

    Attributes:
        per_square_mm: (64,) distance in mm between each fitted and true square centre.
        xy_mm: (64,) the horizontal part of it.
        z_mm: Fitted minus true board height in mm (the same for every square).
        grid_max_mm: Largest distance in mm over the 81 grid corners.
    """

    per_square_mm: np.ndarray
    xy_mm: np.ndarray
    z_mm: float
    grid_max_mm: float

    @property
    def mean_mm(self) -> float:
        """Mean square-centre error in mm."""
        return float(self.per_square_mm.mean())

    @property
    def max_mm(self) -> float:
        """Largest square-centre error in mm."""
        return float(self.per_square_mm.max())

    def to_dict(self) -> dict[str, float]:
        """Return the summary figures (mm)."""
        return {
            "mean_mm": self.mean_mm,
            "max_mm": self.max_mm,
            "xy_mean_mm": float(self.xy_mm.mean()),
            "xy_max_mm": float(self.xy_mm.max()),
            "z_mm": self.z_mm,
            "grid_corner_max_mm": self.grid_max_mm,
        }


def square_errors(fit_or_pose, true_pose: config.BoardPose) -> SquareErrors:
    """Compare a fitted board (a BoardFit or a BoardPose) with the true pose, per square."""
    pose: config.BoardPose = getattr(fit_or_pose, "pose", fit_or_pose)
    centres = board_geometry.square_centres_board()
    fitted = board_geometry.board_to_world(centres, pose)
    truth = board_geometry.board_to_world(centres, true_pose)
    d = (fitted - truth) * 1e3
    grid = board_geometry.grid_points_board().reshape(-1, 2)
    grid_d = board_geometry.board_to_world(grid, pose) - board_geometry.board_to_world(
        grid, true_pose
    )
    return SquareErrors(
        per_square_mm=np.linalg.norm(d, axis=1),
        xy_mm=np.linalg.norm(d[:, :2], axis=1),
        z_mm=float((pose.z - true_pose.z) * 1e3),
        grid_max_mm=float(np.linalg.norm(grid_d, axis=1).max() * 1e3),
    )


def pose_dict(pose: config.BoardPose) -> dict[str, float]:
    """Return a board pose in mm and degrees."""
    return {
        "x_mm": pose.x * 1e3,
        "y_mm": pose.y * 1e3,
        "yaw_deg": math.degrees(pose.yaw),
        "z_mm": pose.z * 1e3,
    }


@dataclass
class LocalizationResult:
    """One localization in a scene, and how far it is from the truth.

    Attributes:
        fit: The fitted board.
        true_pose: The board pose in MuJoCo's data.
        errors: Per-square errors of the fit.
        view: The view localized from.
        image_size: ``(width, height)`` of the captures.
        markers_seen: The marker ids detected in each capture.
        exposure: The exposure the captures were taken at.
        hand_eye: The injected hand-eye error.
        corner_noise_px: The injected corner noise.
        timings_s: ``render`` (all captures and the exposure metering), ``localize`` (detection,
            marker poses and fit over all captures).
        detections: The detections of each capture (id -> (4, 2) corner pixels).
    """

    fit: _localize.BoardFit
    true_pose: config.BoardPose
    errors: SquareErrors
    view: str
    image_size: tuple[int, int]
    markers_seen: list[list[int]]
    exposure: float
    hand_eye: HandEyeError
    corner_noise_px: float
    timings_s: dict[str, float] = field(default_factory=dict)
    detections: list[dict[int, np.ndarray]] = field(default_factory=list, repr=False)

    def to_dict(self) -> dict[str, Any]:
        """Return the result as JSON-ready plain data (mm and degrees)."""
        fitted, true = self.fit.pose, self.true_pose
        return {
            "view": self.view,
            "image_size": list(self.image_size),
            "captures": len(self.markers_seen),
            "markers_seen": self.markers_seen,
            "exposure": self.exposure,
            "hand_eye_error": self.hand_eye.to_dict(),
            "corner_noise_px": self.corner_noise_px,
            "fitted_pose": pose_dict(fitted),
            "true_pose": pose_dict(true),
            "pose_error": {
                "dx_mm": (fitted.x - true.x) * 1e3,
                "dy_mm": (fitted.y - true.y) * 1e3,
                "dz_mm": (fitted.z - true.z) * 1e3,
                "dyaw_deg": math.degrees(_wrap(fitted.yaw - true.yaw)),
            },
            "fit_rms_mm": self.fit.rms_mm,
            "marker_residuals_mm": {str(k): v for k, v in self.fit.residuals_mm.items()},
            "square_error": self.errors.to_dict(),
            "timings_s": dict(self.timings_s),
        }


def localize_in_scene(
    scene: "TwinScene",
    *,
    captures: int = DEFAULT_CAPTURES,
    camera: CameraSettings = CameraSettings(),
    hand_eye: HandEyeError = HandEyeError(),
    corner_noise_px: float = 0.0,
    rng: np.random.Generator | None = None,
    view: str = LOCALIZATION_VIEW,
    renderer: "SceneRenderer | None" = None,
    expected_pose: config.BoardPose | None = config.BoardPose(),
    move_arm: bool = True,
) -> LocalizationResult:
    """Localize the board in a scene as the robot does, and measure the error against the truth.

    Moves the arm to the view's pose (for a robot view, unless ``move_arm`` is False), meters the
    exposure, renders ``captures`` captures, detects the markers, estimates their positions
    through the believed camera pose (the true one with ``hand_eye``), averages and fits.

    Args:
        scene: The scene (its lights are changed during the captures and restored after).
        captures: Number of captures to average (SPEC: 5).
        camera: Sensor model.
        hand_eye: Injected hand-eye calibration error.
        corner_noise_px: Extra Gaussian noise on detected corners (px).
        rng: Random generator of the noise (default: seeded with 0).
        view: The view to localize from.
        renderer: A renderer of this scene to reuse (one is made and closed otherwise).
        expected_pose: The placement the robot expects, for the not-in-view check (None: off).
        move_arm: Put the arm in the view's pose first.

    Returns:
        The result.

    Raises:
        ValueError: For fewer than one capture or an image larger than the scene renders.
        twin.errors.UnknownViewError: For an unknown view.
        twin.errors.BoardNotInViewError, twin.errors.MarkersNotFoundError,
            twin.errors.InconsistentMarkersError: See :func:`localize_detections`.
    """
    from twin.scenes import views
    from twin.scenes.render import SceneRenderer, extrinsics, intrinsics

    if captures < 1:
        raise ValueError(f"need at least one capture, got {captures}")
    rng = rng if rng is not None else np.random.default_rng(0)
    K = intrinsics(scene, view, camera.width, camera.height).matrix()
    if move_arm and view in views.ROBOT_VIEWS:
        set_arm_pose(scene, view)
    T_true = extrinsics(scene, view)
    own = renderer is None
    renderer = renderer if renderer is not None else SceneRenderer(scene)
    lights = Lights(scene)
    try:
        t0 = time.perf_counter()
        exposure = (
            auto_exposure(renderer, view, lights) if camera.auto_exposure else camera.exposure
        )
        images = capture_images(renderer, view, captures, camera, rng, lights, exposure)
        t1 = time.perf_counter()
    finally:
        lights.restore()
        if own:
            renderer.close()
    detections = [_markers.detect_markers(image) for image in images]
    fit = localize_detections(
        detections,
        K,
        hand_eye.apply(T_true),
        corner_noise_px=corner_noise_px,
        rng=rng,
        expected_pose=expected_pose,
        image_size=(camera.width, camera.height),
    )
    t2 = time.perf_counter()
    truth = true_board_pose(scene)
    return LocalizationResult(
        fit=fit,
        true_pose=truth,
        errors=square_errors(fit, truth),
        view=view,
        image_size=(camera.width, camera.height),
        markers_seen=[sorted(d) for d in detections],
        exposure=float(exposure),
        hand_eye=hand_eye,
        corner_noise_px=float(corner_noise_px),
        timings_s={"render": t1 - t0, "localize": t2 - t1},
        detections=detections,
    )


def view_geometry(
    scene: "TwinScene",
    fit_or_pose,
    view: str,
    width: int,
    height: int,
    require_inside: bool = True,
) -> BoardImageGeometry:
    """Project a fitted board into one view of the scene (e.g. the ready view for recognition).

    Args:
        scene: The scene (its camera of that view gives the intrinsics and the pose).
        fit_or_pose: A :class:`~twin.perception.localize.BoardFit` or a board pose.
        view: The view.
        width: Image width in pixels.
        height: Image height in pixels.
        require_inside: Raise unless the playing area lies wholly inside the image.

    Raises:
        twin.errors.BoardNotInViewError: ``require_inside`` and the board is not in the image.
    """
    from twin.scenes.render import extrinsics, intrinsics

    K = intrinsics(scene, view, width, height)
    return board_geometry_in_view(
        fit_or_pose,
        K.matrix(),
        extrinsics(scene, view),
        image_size=(width, height) if require_inside else None,
    )


# ---------------------------------------------------------------------------------------------
# Randomized scenes
# ---------------------------------------------------------------------------------------------
def randomized_board_pose(
    rng: np.random.Generator,
    max_shift: float = DEFAULT_MAX_SHIFT,
    max_yaw_deg: float = DEFAULT_MAX_YAW_DEG,
    base: config.BoardPose = config.BoardPose(),
) -> config.BoardPose:
    """Return the default board placement moved by up to ``max_shift`` per axis and turned by up to
    ``max_yaw_deg`` (uniform)."""
    dx, dy = rng.uniform(-max_shift, max_shift, size=2)
    dyaw = math.radians(rng.uniform(-max_yaw_deg, max_yaw_deg))
    return config.BoardPose(x=base.x + dx, y=base.y + dy, yaw=base.yaw + dyaw, z=base.z)


def seed_streams(seed: int | None, n: int = 3) -> list[np.random.Generator]:
    """Return ``n`` independent generators from one seed (placement, noise, hand-eye direction)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]


def build_localization_scene(
    fen: str = "startpos",
    board_pose: config.BoardPose | None = None,
    seed: int | None = None,
    camera: CameraSettings = CameraSettings(),
    panda_path: str | None = None,
) -> "TwinScene":
    """Build a scene for localization: the arm in the hover pose, offscreen buffer for ``camera``.

    Args:
        fen: The position.
        board_pose: Where the board lies (default: the default placement).
        seed: Seed of the pieces' jitter within their squares.
        camera: The capture size the scene must render.
        panda_path: A Panda model directory.

    Raises:
        twin.errors.InvalidFenError: For a bad FEN.
    """
    from twin.scenes.builder import DEFAULT_OFFSCREEN, SceneConfig, build_scene

    offscreen = (max(camera.width, DEFAULT_OFFSCREEN[0]), max(camera.height, DEFAULT_OFFSCREEN[1]))
    return build_scene(
        SceneConfig(
            fen=fen,
            board_pose=board_pose or config.BoardPose(),
            seed=seed,
            arm_pose=LOCALIZATION_VIEW,
            panda_path=panda_path,
            offscreen=offscreen,
        )
    )
