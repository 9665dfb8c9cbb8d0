"""The options every task takes, checked before any scene is built.

A task is configured by keyword arguments of :func:`twin.envs.make`; those common to both tasks
(what the robot sees, how it is commanded, how fast, from which belief) are an
:class:`EnvOptions`, each checked here so that a bad value is one :class:`EnvError` line naming
the option, before MuJoCo builds anything. The task's own options (the piece, its squares) are
checked by the task's module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from twin.closedloop.error_model import ErrorModel
from twin.envs.errors import EnvError

#: The action modes (see :mod:`twin.envs.actions`).
ACTION_MODES = ("ee_delta", "joint")
#: Where the robot's belief of the board comes from: its own hover localization (through the
#: error model) or the simulator's truth (the oracle; no capture, faster resets).
BELIEFS = ("localized", "truth")
#: Where the arm starts an episode (a robot view's pose, :mod:`twin.kinematics.views`).
START_POSES = ("hover", "ready")
#: Physics steps are 2 ms (:data:`twin.scenes.builder.TIMESTEP`): a control rate must divide 500.
PHYSICS_HZ = 500
#: Largest hand-camera image side the options take (px): RL images are small, and the scene's
#: off-screen buffer is the ZED2's 1920 x 1080.
MAX_IMAGE_SIDE = 1080


@dataclass(frozen=True)
class EnvOptions:
    """The options common to both tasks.

    Attributes:
        image_size: (height, width) of the hand-camera image (px).
        images: Whether to render the hand camera at all (False: no ``hand_image``, much faster).
        shadows: Whether the images draw shadows (on a software renderer the shadow map costs
            some four times the rest of a small image; see ``docs/envs.md``).
        action: ``ee_delta`` or ``joint`` (:mod:`twin.envs.actions`).
        control_hz: Actions per simulated second; each action holds for ``500 / control_hz``
            physics steps.
        step_limit: Actions per episode before it is truncated (None: the task's default).
        belief: ``localized`` or ``truth`` (:data:`BELIEFS`).
        error_model: The error model of a localized belief and of the arm's positioning:
            ``fitted`` (the twin's Table 3 fit), ``zero`` (the perfect robot) or an
            :class:`~twin.closedloop.error_model.ErrorModel`.
        start: The arm's pose at the start of an episode (:data:`START_POSES`).
        panda_path: A Panda model directory (None: the cached Menagerie model).
    """

    image_size: tuple[int, int] = (64, 64)
    images: bool = True
    shadows: bool = False
    action: str = "ee_delta"
    control_hz: float = 25.0
    step_limit: int | None = None
    belief: str = "localized"
    error_model: str | ErrorModel = "fitted"
    start: str = "hover"
    panda_path: str | None = None

    @property
    def substeps(self) -> int:
        """Physics steps per action."""
        return int(round(PHYSICS_HZ / self.control_hz))

    def model(self) -> ErrorModel:
        """Return the error model the option names."""
        if isinstance(self.error_model, ErrorModel):
            return self.error_model
        return ErrorModel.zero() if self.error_model == "zero" else ErrorModel()


def option_names() -> tuple[str, ...]:
    """Return the names of the common options."""
    return tuple(f.name for f in fields(EnvOptions))


def _choice(task: str, name: str, value, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise EnvError(f"{task}: {name}={value!r} is not one of {', '.join(choices)}")


def check_options(task: str, options: EnvOptions) -> EnvOptions:
    """Return the options with the image size as a tuple of ints, or raise on a bad value.

    Raises:
        EnvError: Naming the task, the option and what it takes.
    """
    try:
        height, width = (int(v) for v in options.image_size)
    except (TypeError, ValueError):
        raise EnvError(f"{task}: image_size={options.image_size!r} is not (height, width)") \
            from None
    if not (0 < height <= MAX_IMAGE_SIDE and 0 < width <= MAX_IMAGE_SIDE):
        raise EnvError(f"{task}: image_size=({height}, {width}) needs sides in 1..{MAX_IMAGE_SIDE}")
    _choice(task, "action", options.action, ACTION_MODES)
    _choice(task, "belief", options.belief, BELIEFS)
    _choice(task, "start", options.start, START_POSES)
    if not isinstance(options.error_model, ErrorModel):
        _choice(task, "error_model", options.error_model, ("fitted", "zero"))
    hz = options.control_hz
    if not (isinstance(hz, (int, float)) and math.isfinite(hz) and 0 < hz <= PHYSICS_HZ
            and abs(PHYSICS_HZ / hz - round(PHYSICS_HZ / hz)) < 1e-9):
        raise EnvError(f"{task}: control_hz={hz!r} must divide the physics rate of "
                       f"{PHYSICS_HZ} Hz (e.g. 25, 50, 100)")
    limit = options.step_limit
    if limit is not None and (isinstance(limit, bool) or not isinstance(limit, int) or limit < 1):
        raise EnvError(f"{task}: step_limit={limit!r} must be a whole number of actions >= 1")
    return EnvOptions(**{**{f.name: getattr(options, f.name) for f in fields(EnvOptions)},
                         "image_size": (height, width)})
