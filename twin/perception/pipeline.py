"""Board localization in the twin: scene -> captures -> markers -> fit -> error against the truth.

The real robot (SPEC, "Board and markers") moves its hand camera to the high, vertical "hover"
view, takes several captures, estimates each ArUco marker's position from the camera intrinsics
and the camera pose it believes (forward kinematics and its hand-eye calibration), averages the
positions over the captures and fits the 8 x 8 grid to them. This module does the same on a
MuJoCo scene and measures the result against the simulator's ground truth:

* :func:`capture_images`: the captures, through the capture model (the scene's lights,
  :class:`twin.scenes.lights.SceneLights`, and the sensor, :mod:`twin.scenes.sensor`) with the
  settings of :class:`~twin.perception.localization_scene.CameraSettings`: every capture with
  its own light flicker and sensor noise, at the exposure auto exposure metered.
* :func:`localize_detections`: marker detections of K captures -> the fitted board, with an
  optional hand-eye calibration error (:class:`~twin.perception.hand_eye.HandEyeError`) in the
  believed camera pose and extra noise on the detected corners.
* :func:`localize_in_scene`: the whole pipeline, with the per-square error of the fit
  (:mod:`twin.perception.localization_errors`) against the board pose in MuJoCo's data
  (:func:`~twin.perception.localization_scene.true_board_pose`).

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

from twin import config
from twin.core.transforms import wrap_angle_modulo
from twin.perception import localize as _localize
from twin.perception import markers as _markers
from twin.perception.hand_eye import HandEyeError
from twin.perception.localization_errors import SquareErrors, pose_dict, square_errors
from twin.perception.localization_scene import (LOCALIZATION_VIEW, CameraSettings, set_arm_pose,
                                                true_board_pose)

if TYPE_CHECKING:  # MuJoCo and the scene are imported lazily, inside the functions
    from twin.scenes.builder import TwinScene
    from twin.scenes.lights import SceneLights
    from twin.scenes.render import SceneRenderer


def capture_images(
    renderer: "SceneRenderer",
    view: str,
    count: int,
    camera: CameraSettings,
    rng: np.random.Generator,
    lights: "SceneLights | None" = None,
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
    from twin.scenes.sensor import add_noise

    images = []
    for _ in range(count):
        if lights is not None:
            factors = None
            if camera.light_jitter > 0:
                factors = 1.0 + camera.light_jitter * rng.standard_normal(lights.count)
                factors = np.clip(factors, 0.5, 1.5)
            lights.set_exposure(exposure, factors)
        image = renderer.render(view, camera.width, camera.height)
        images.append(add_noise(image, camera.sensor_noise, rng))
    if lights is not None:
        lights.set_exposure(exposure)
    return images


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
                "dyaw_deg": math.degrees(wrap_angle_modulo(fitted.yaw - true.yaw)),
            },
            "fit_rms_mm": self.fit.rms_mm,
            "marker_residuals_mm": {str(k): v for k, v in self.fit.residuals_mm.items()},
            "square_error": self.errors.to_dict(),
            "timings_s": dict(self.timings_s),
        }


def localize_in_scene(
    scene: "TwinScene",
    *,
    captures: int = config.LOCALIZATION_CAPTURES,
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
    from twin.kinematics.views import ROBOT_VIEWS
    from twin.scenes.lights import SceneLights
    from twin.scenes.render import SceneRenderer, extrinsics, intrinsics
    from twin.scenes.sensor import auto_exposure

    if captures < 1:
        raise ValueError(f"need at least one capture, got {captures}")
    rng = rng if rng is not None else np.random.default_rng(0)
    K = intrinsics(scene, view, camera.width, camera.height).matrix()
    if move_arm and view in ROBOT_VIEWS:
        set_arm_pose(scene, view)
    T_true = extrinsics(scene, view)
    own = renderer is None
    renderer = renderer if renderer is not None else SceneRenderer(scene)
    lights = SceneLights(scene)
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
