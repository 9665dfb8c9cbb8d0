"""An error model of the hand-eye calibration: the camera pose the localizer believes.

The robot estimates each marker's position through the camera pose it believes (forward
kinematics and its hand-eye calibration). :class:`HandEyeError` injects a calibration error, a
rigid transform in the camera's optical frame, to show how localization error grows with it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from twin.core.transforms import unit
from twin.perception.localize import inject_hand_eye_error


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
        t_dir = unit(rng.standard_normal(3))
        r_dir = unit(rng.standard_normal(3))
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
        return inject_hand_eye_error(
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
