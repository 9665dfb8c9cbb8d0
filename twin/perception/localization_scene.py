"""The scene the robot localizes the board in: its set-up, its ground truth, its randomization.

* :class:`CameraSettings`: how the robot's captures are taken (size, sensor noise, light
  flicker, exposure), the parameters that :mod:`twin.perception.pipeline` passes to the capture
  model (:mod:`twin.scenes.lights`, :mod:`twin.scenes.sensor`).
* :func:`build_localization_scene` and :func:`set_arm_pose`: a scene with the arm in a robot
  view's pose, as the real arm stands when it takes that view.
* :func:`true_board_pose`: the board pose in MuJoCo's data, the truth localization is measured
  against.
* :func:`view_geometry`: a fitted board projected into any view of the scene (the ready view,
  the side views), through :func:`twin.perception.projection.board_geometry_in_view`, the one
  image-space board geometry that recognition crops use.
* Randomized scenes (for the command and the benchmark): :func:`randomized_board_pose`,
  :func:`random_light_perturbation` / :func:`randomize_lighting`, :func:`seed_streams`.

MuJoCo and the scene are imported lazily, inside the functions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from twin import config
from twin.core.transforms import unit
from twin.perception.projection import BoardImageGeometry, board_geometry_in_view

if TYPE_CHECKING:
    from twin.scenes.builder import TwinScene
    from twin.scenes.lights import LightPerturbation

#: The view the robot localizes the board from (SPEC: a high, vertical view).
LOCALIZATION_VIEW = "hover"
#: Largest random shift (m, per axis) and turn (deg) of a randomized board placement.
DEFAULT_MAX_SHIFT = 0.03
DEFAULT_MAX_YAW_DEG = 3.0


@dataclass(frozen=True)
class CameraSettings:
    """How a capture is taken (twin defaults; the paper gives none of these).

    Every capture is rendered anew, with a small random change of each light's intensity and
    fresh Gaussian sensor noise, so that K captures differ and averaging them means something.

    Attributes:
        width: Image width in pixels (default the ZED2's HD1080, as on the robot).
        height: Image height in pixels.
        sensor_noise: Standard deviation of the Gaussian sensor noise, in 8-bit gray levels,
            added to each pixel and channel of each capture (0 for none).
        light_jitter: Relative standard deviation of each light's intensity, drawn anew for
            every capture (0 for none).
        auto_exposure: Meter the view and scale the lights so that the image does not clip
            (see :func:`twin.scenes.sensor.auto_exposure`); if False, ``exposure`` is used as
            it is.
        exposure: The exposure (scale of every light) when ``auto_exposure`` is False.
    """

    width: int = config.CAMERA_WIDTH
    height: int = config.CAMERA_HEIGHT
    sensor_noise: float = 2.0
    light_jitter: float = 0.02
    auto_exposure: bool = True
    exposure: float = 1.0


# ---------------------------------------------------------------------------------------------
# The scene: ground truth, arm pose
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

    from twin.assets.robot import ARM_JOINTS
    from twin.kinematics.views import view_arm_qpos
    from twin.scenes.builder import PANDA_PREFIX

    q = view_arm_qpos(view, scene.config.panda_path)
    for name, value in zip(ARM_JOINTS, q):
        scene.data.joint(PANDA_PREFIX + name).qpos[0] = value
        scene.data.actuator(PANDA_PREFIX + name.replace("joint", "actuator")).ctrl[0] = value
    mujoco.mj_forward(scene.model, scene.data)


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


def random_light_perturbation(
    nlight: int,
    rng: np.random.Generator,
    intensity: tuple[float, float] = (0.6, 1.4),
    direction_deg: float = 15.0,
    position_m: float = 0.15,
) -> "LightPerturbation":
    """Draw a random change of ``nlight`` lights and the headlight: intensity, direction, place.

    Each light's (and the headlight's) intensity is scaled by a factor drawn uniformly from
    ``intensity``, its direction turned by up to ``direction_deg`` about a random axis and its
    position moved by up to ``position_m`` per axis.
    """
    from twin.scenes.lights import LightPerturbation

    scales, rotvecs, shifts = [], [], []
    for _ in range(nlight):
        scales.append(rng.uniform(*intensity))
        axis = unit(rng.standard_normal(3))
        rotvecs.append(axis * math.radians(rng.uniform(0.0, direction_deg)))
        shifts.append(rng.uniform(-position_m, position_m, size=3))
    return LightPerturbation(tuple(scales), tuple(rotvecs), tuple(shifts), rng.uniform(*intensity))


def randomize_lighting(
    scene: "TwinScene",
    rng: np.random.Generator,
    intensity: tuple[float, float] = (0.6, 1.4),
    direction_deg: float = 15.0,
    position_m: float = 0.15,
) -> None:
    """Change the scene's lights at random (for benchmarks and data): intensity, direction, place.

    Draws :func:`random_light_perturbation` and applies it to the compiled model
    (:meth:`twin.scenes.lights.SceneLights.perturb`); no rebuild.
    """
    from twin.scenes.lights import SceneLights

    change = random_light_perturbation(scene.model.nlight, rng, intensity, direction_deg,
                                       position_m)
    SceneLights(scene).perturb(change)


def seed_streams(seed: int | None, n: int = 3) -> list[np.random.Generator]:
    """Return ``n`` independent generators from one seed (placement, noise, hand-eye direction)."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(n)]
