"""The scene's lights, owned in one place: set from parameters, scaled by an exposure, restored.

:class:`SceneLights` holds a compiled scene's lights (every light of the model and the
headlight) for whoever changes them: the data generator, which sets each light from its
randomized parameters, and the robot's own captures (localization), which scale the lights by
an exposure and a per-capture flicker and put them back afterwards. The callers draw the
parameters; this module only writes them into the model:

* :meth:`SceneLights.apply`: each named light's switch, type, place, direction, colour, shadow
  and cone, and the ambient level (the headlight);
* :meth:`SceneLights.set_exposure`: every light scaled by an exposure times per-light factors
  (MuJoCo's shading is linear in the lights, so this is the camera's exposure);
* :meth:`SceneLights.perturb`: each light's intensity scaled, its direction turned and its
  position moved (:class:`LightPerturbation`);
* :meth:`SceneLights.restore`: the remembered intensities back.

The intensities that the exposure scales and :meth:`SceneLights.restore` puts back are those
remembered when the object was made, or after its last :meth:`~SceneLights.apply` or
:meth:`~SceneLights.perturb`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterable, Protocol, Sequence

import mujoco
import numpy as np

from twin.core.transforms import Rotation, unit

if TYPE_CHECKING:
    from twin.scenes.builder import TwinScene


class LightSetting(Protocol):
    """What :meth:`SceneLights.apply` reads of one light's parameters (e.g. the data generator's
    :class:`twin.datagen.randomize.LightParams`)."""

    name: str
    active: bool
    directional: bool
    pos: Sequence[float]
    dir: Sequence[float]
    diffuse: Sequence[float]
    specular: Sequence[float]
    castshadow: bool
    cutoff_deg: float
    exponent: float


@dataclass(frozen=True)
class LightPerturbation:
    """A change of every light of a model (see :meth:`SceneLights.perturb`).

    Attributes:
        scales: Per model light, the factor of its diffuse and specular intensity (floats).
        rotvecs: Per model light, the rotation vector (rad) that turns its direction.
        shifts: Per model light, the (3,) move of its position (m).
        headlight_scale: The factor of the headlight's ambient and diffuse intensity.
    """

    scales: Sequence[float]
    rotvecs: Sequence[np.ndarray]
    shifts: Sequence[np.ndarray]
    headlight_scale: float


class SceneLights:
    """A scene's lights: every light of its model and the headlight (ambient, diffuse, specular).

    Args:
        scene: The scene whose model's lights are controlled.
    """

    def __init__(self, scene: "TwinScene"):
        self.scene = scene
        self.model = scene.model
        m = self.model
        self._ids = {m.light(i).name: i for i in range(m.nlight)}
        self.remember()

    @property
    def count(self) -> int:
        """Number of intensity factors :meth:`set_exposure` takes: the lights and the headlight."""
        return int(self.model.nlight) + 1

    def remember(self) -> None:
        """Remember the current intensities as the ones exposure scales and restore puts back."""
        m = self.model
        self._diffuse = m.light_diffuse.copy()
        self._ambient = m.light_ambient.copy()
        self._specular = m.light_specular.copy()
        h = m.vis.headlight
        self._head = (h.ambient.copy(), h.diffuse.copy(), h.specular.copy())

    def apply(self, lights: Iterable[LightSetting], ambient: float) -> None:
        """Set each named light from its parameters, and the headlight to an ambient level.

        The headlight's ambient term is ``ambient``, its diffuse term half of it, no specular.
        Does not run ``mj_forward`` (the caller does, once everything is set).
        """
        m = self.model
        for light in lights:
            i = self._ids[light.name]
            m.light_active[i] = light.active
            m.light_type[i] = (mujoco.mjtLightType.mjLIGHT_DIRECTIONAL if light.directional
                               else mujoco.mjtLightType.mjLIGHT_SPOT)
            m.light_pos[i] = light.pos
            m.light_dir[i] = light.dir
            m.light_diffuse[i] = light.diffuse
            m.light_specular[i] = light.specular
            m.light_castshadow[i] = light.castshadow
            m.light_cutoff[i] = light.cutoff_deg
            m.light_exponent[i] = light.exponent
        m.vis.headlight.ambient[:] = ambient
        m.vis.headlight.diffuse[:] = 0.5 * ambient
        m.vis.headlight.specular[:] = 0.0
        self.remember()

    def set_exposure(self, exposure: float = 1.0, factors: np.ndarray | None = None) -> None:
        """Scale every remembered light by ``exposure`` and light i by ``factors[i]`` (last:
        the headlight)."""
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
        self.set_exposure(1.0)

    def perturb(self, change: LightPerturbation) -> None:
        """Scale, turn and move every light of the model, scale the headlight; run ``mj_forward``.

        Works on the compiled model; no rebuild.
        """
        m = self.model
        for i in range(m.nlight):
            f = change.scales[i]
            m.light_diffuse[i] *= f
            m.light_specular[i] *= f
            turn = Rotation.from_rotvec(change.rotvecs[i])
            m.light_dir[i] = unit(turn.apply(m.light_dir[i]))
            m.light_pos[i] += change.shifts[i]
        f = change.headlight_scale
        h = m.vis.headlight
        h.ambient[:] = h.ambient * f
        h.diffuse[:] = h.diffuse * f
        mujoco.mj_forward(m, self.scene.data)
        self.remember()
