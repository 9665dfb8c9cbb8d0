"""The error model: what separates the robot's belief from the truth, drawn afresh per trial.

Six sources, every parameter in :mod:`twin.config` with its source or its fit:

* ``hand_eye_translation``: the hand-eye calibration's translation error, a systematic part
  (the one calibration the robot has; :data:`~twin.config.HAND_EYE_BIAS_BOARD_PLANE`, fitted)
  plus a random part per axis (:data:`~twin.config.HAND_EYE_TRANSLATION_SIGMA`, fitted);
* ``hand_eye_rotation``: its rotation error per axis;
* ``intrinsics``: the camera's focal-length and principal-point errors;
* ``board_height``: the believed height of the board;
* ``arm``: the arm's absolute positioning error, one draw at the hover pose (it moves the camera
  the robot localizes with) and one at the board (it moves the fingers);
* ``image_noise``: the sensor noise of the hover captures.

:meth:`ErrorModel.draw` turns a model into one trial's :class:`ErrorDraw`;
:meth:`ErrorModel.without` sets one source to zero (the ablation); :meth:`ErrorModel.zero` is
the perfect robot.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from twin import config
from twin.perception.hand_eye import HandEyeError

#: The sources, in the order of the ablation table.
SOURCES = ("hand_eye_translation", "hand_eye_rotation", "intrinsics", "board_height", "arm",
           "image_noise")


class UnknownErrorSourceError(ValueError):
    """An ablation names a source the model does not have."""


@dataclass(frozen=True)
class ErrorDraw:
    """One trial's errors.

    Attributes:
        hand_eye: The hand-eye error the localizer's camera pose carries (optical frame).
        focal_scale: Believed focal length over the true one.
        principal_point_px: (dx, dy) of the believed principal point (px).
        board_height: Added to the localized board height (m).
        arm_hover: World offset (m) of the real camera from where the robot believes it is at
            the hover pose.
        arm_board: World offset (m) the real arm adds to every target at the board.
        image_noise: Sensor noise of the hover captures (gray levels).
    """

    hand_eye: HandEyeError
    focal_scale: float
    principal_point_px: tuple[float, float]
    board_height: float
    arm_hover: tuple[float, float, float]
    arm_board: tuple[float, float, float]
    image_noise: float

    def believed_intrinsics(self, K: np.ndarray) -> np.ndarray:
        """Return the intrinsic matrix the robot believes, given the true one."""
        Kb = np.asarray(K, dtype=float).copy()
        Kb[0, 0] *= self.focal_scale
        Kb[1, 1] *= self.focal_scale
        Kb[0, 2] += self.principal_point_px[0]
        Kb[1, 2] += self.principal_point_px[1]
        return Kb

    def believed_camera(self, T_true: np.ndarray, arm: tuple[float, float, float]) -> np.ndarray:
        """Return the camera pose the robot believes, given the true one and the arm's error.

        The real arm stands ``arm`` away from where the robot believes (its camera with it), so
        the believed pose is the true one moved back by ``arm``, with the hand-eye error.
        """
        T = np.asarray(T_true, dtype=float).copy()
        T[:3, 3] -= np.asarray(arm, dtype=float)
        return self.hand_eye.apply(T)

    def to_dict(self) -> dict:
        """Return the draw in mm, degrees and pixels."""
        return {"hand_eye": self.hand_eye.to_dict(), "focal_scale": self.focal_scale,
                "principal_point_px": list(self.principal_point_px),
                "board_height_mm": self.board_height * 1e3,
                "arm_hover_mm": [v * 1e3 for v in self.arm_hover],
                "arm_board_mm": [v * 1e3 for v in self.arm_board],
                "image_noise": self.image_noise}


@dataclass(frozen=True)
class ErrorModel:
    """Means and spreads of the error sources (defaults: :mod:`twin.config`).

    Attributes:
        hand_eye_bias_board: Systematic hand-eye translation error, as the world (x, y) offset it
            gives the localized board in the hover view (m); turned into the camera's optical
            frame at draw time.
        hand_eye_translation_sigma: Random hand-eye translation per axis across the optical
            axis (m).
        hand_eye_rotation_sigma_deg: Random hand-eye rotation per axis (deg).
        focal_sigma: Relative focal-length error.
        principal_point_sigma_px: Principal-point error per axis (px).
        board_height_sigma: Board-height error (m).
        arm_sigma: Arm positioning error per axis (m).
        image_noise: Sensor noise of the captures (gray levels).
    """

    hand_eye_bias_board: tuple[float, float] = config.HAND_EYE_BIAS_BOARD_PLANE
    hand_eye_translation_sigma: float = config.HAND_EYE_TRANSLATION_SIGMA
    hand_eye_rotation_sigma_deg: float = config.HAND_EYE_ROTATION_SIGMA_DEG
    focal_sigma: float = config.FOCAL_LENGTH_SIGMA
    principal_point_sigma_px: float = config.PRINCIPAL_POINT_SIGMA_PX
    board_height_sigma: float = config.BOARD_HEIGHT_SIGMA
    arm_sigma: float = config.ARM_POSITION_SIGMA
    image_noise: float = config.IMAGE_NOISE_LEVELS

    @classmethod
    def zero(cls) -> "ErrorModel":
        """Return the perfect robot: every source zero."""
        return cls((0.0, 0.0), 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    def without(self, source: str) -> "ErrorModel":
        """Return the model with one source (see :data:`SOURCES`) set to zero."""
        fields = {
            "hand_eye_translation": {"hand_eye_bias_board": (0.0, 0.0),
                                     "hand_eye_translation_sigma": 0.0},
            "hand_eye_rotation": {"hand_eye_rotation_sigma_deg": 0.0},
            "intrinsics": {"focal_sigma": 0.0, "principal_point_sigma_px": 0.0},
            "board_height": {"board_height_sigma": 0.0},
            "arm": {"arm_sigma": 0.0},
            "image_noise": {"image_noise": 0.0},
        }
        if source not in fields:
            raise UnknownErrorSourceError(
                f"unknown error source {source!r}: choose from {', '.join(SOURCES)}")
        return replace(self, **fields[source])

    def draw(self, rng: np.random.Generator, R_hover_cam: np.ndarray) -> ErrorDraw:
        """Draw one trial's errors.

        Args:
            rng: The trial's generator.
            R_hover_cam: World rotation of the hover view's optical frame (turns the board-plane
                bias into the calibration's optical-frame translation).
        """
        bias_world = np.array([*self.hand_eye_bias_board, 0.0])
        bias_optical = np.asarray(R_hover_cam, dtype=float).T @ bias_world
        across = rng.normal(0.0, 1.0, 3) * self.hand_eye_translation_sigma
        across[2] = 0.0  # along the optical axis it is a depth error: the board-height source
        translation = bias_optical + across
        rotation = rng.normal(0.0, 1.0, 3) * self.hand_eye_rotation_sigma_deg
        hand_eye = HandEyeError(tuple(float(v) for v in translation),
                                tuple(float(v) for v in rotation))
        focal = 1.0 + float(rng.normal()) * self.focal_sigma
        principal = tuple(float(v) for v in rng.normal(0.0, 1.0, 2) * self.principal_point_sigma_px)
        height = float(rng.normal()) * self.board_height_sigma
        arm_hover = tuple(float(v) for v in rng.normal(0.0, 1.0, 3) * self.arm_sigma)
        arm_board = tuple(float(v) for v in rng.normal(0.0, 1.0, 3) * self.arm_sigma)
        return ErrorDraw(hand_eye, focal, principal, height, arm_hover, arm_board,
                         self.image_noise)

    def to_dict(self) -> dict:
        """Return the model's parameters (SI units and degrees, as in the config)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data: dict) -> "ErrorModel":
        """Return a model from :meth:`to_dict`'s output."""
        values = dict(data)
        values["hand_eye_bias_board"] = tuple(values["hand_eye_bias_board"])
        return cls(**values)
