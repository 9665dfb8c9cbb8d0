"""SceneLights: lights set from parameters, scaled by an exposure, perturbed, restored exactly."""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import mujoco
import numpy as np
import pytest

from twin.scenes.lights import LightPerturbation, SceneLights
from twin.scenes.render import SceneRenderer
from twin.scenes.sensor import auto_exposure

_XML = """
<mujoco>
  <visual><headlight ambient="0.1 0.1 0.1" diffuse="0.4 0.4 0.4" specular="0.2 0.2 0.2"/></visual>
  <worldbody>
    <light name="key" pos="0 0 2" dir="0 0 -1" diffuse="0.7 0.6 0.5" specular="0.3 0.3 0.3"/>
    <light name="fill" pos="1 0 2" dir="0 0.6 -0.8" diffuse="0.2 0.2 0.3" ambient="0.05 0.05 0.05"/>
    <geom type="plane" size="1 1 0.1"/>
  </worldbody>
</mujoco>
"""
_FIELDS = ("light_diffuse", "light_ambient", "light_specular", "light_dir", "light_pos")
_HEAD = ("ambient", "diffuse", "specular")


def _tiny_scene():
    model = mujoco.MjModel.from_xml_string(_XML)
    return SimpleNamespace(model=model, data=mujoco.MjData(model))


def _snapshot(model) -> dict[str, np.ndarray]:
    shot = {f: getattr(model, f).copy() for f in _FIELDS}
    shot.update({"head_" + f: getattr(model.vis.headlight, f).copy() for f in _HEAD})
    return shot


def _assert_same(a: dict, b: dict) -> None:
    for key in a:
        assert np.array_equal(a[key], b[key]), key


@dataclass
class _Light:
    name: str
    active: bool = True
    directional: bool = False
    pos: tuple = (0.1, 0.2, 1.5)
    dir: tuple = (0.0, 0.0, -1.0)
    diffuse: tuple = (0.5, 0.4, 0.3)
    specular: tuple = (0.1, 0.1, 0.1)
    castshadow: bool = False
    cutoff_deg: float = 35.0
    exponent: float = 2.0


def test_exposure_scales_every_light_and_restore_is_exact():
    scene = _tiny_scene()
    before = _snapshot(scene.model)
    lights = SceneLights(scene)
    assert lights.count == 3  # two lights and the headlight
    lights.set_exposure(0.5, np.array([1.0, 2.0, 4.0]))
    m = scene.model
    np.testing.assert_allclose(m.light_diffuse[0], before["light_diffuse"][0] * 0.5, rtol=1e-6)
    np.testing.assert_allclose(m.light_ambient[1], before["light_ambient"][1] * 1.0, rtol=1e-6)
    np.testing.assert_allclose(m.vis.headlight.diffuse, before["head_diffuse"] * 2.0, rtol=1e-6)
    lights.restore()
    _assert_same(before, _snapshot(m))


def test_apply_sets_each_named_light_and_becomes_the_restored_state():
    scene = _tiny_scene()
    lights = SceneLights(scene)
    lights.apply([_Light("fill", directional=True, castshadow=True)], ambient=0.2)
    m, i = scene.model, scene.model.light("fill").id
    assert m.light_type[i] == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    assert bool(m.light_castshadow[i]) and m.light_cutoff[i] == pytest.approx(35.0)
    np.testing.assert_array_equal(m.light_pos[i], [0.1, 0.2, 1.5])
    np.testing.assert_allclose(m.light_diffuse[i], [0.5, 0.4, 0.3], rtol=1e-6)
    np.testing.assert_allclose(m.vis.headlight.ambient, [0.2] * 3, rtol=1e-6)
    np.testing.assert_allclose(m.vis.headlight.diffuse, [0.1] * 3, rtol=1e-6)
    assert not m.vis.headlight.specular.any()
    applied = _snapshot(m)
    lights.set_exposure(3.0)
    lights.restore()
    _assert_same(applied, _snapshot(m))
    with pytest.raises(KeyError):
        lights.apply([_Light("no_such_light")], ambient=0.2)


def test_perturb_scales_turns_and_moves():
    scene = _tiny_scene()
    before = _snapshot(scene.model)
    turn = np.array([0.0, 0.0, np.pi / 2])  # a quarter turn about z
    change = LightPerturbation(scales=(2.0, 1.0), rotvecs=(np.zeros(3), turn),
                               shifts=(np.array([0.0, 0.0, 0.1]), np.zeros(3)),
                               headlight_scale=0.5)
    SceneLights(scene).perturb(change)
    m = scene.model
    np.testing.assert_allclose(m.light_diffuse[0], before["light_diffuse"][0] * 2.0, rtol=1e-6)
    np.testing.assert_allclose(m.light_specular[1], before["light_specular"][1], rtol=1e-6)
    np.testing.assert_allclose(m.light_dir[1], [-0.6, 0.0, -0.8], atol=1e-12)
    np.testing.assert_allclose(m.light_pos[0], before["light_pos"][0] + [0.0, 0.0, 0.1])
    np.testing.assert_allclose(m.vis.headlight.ambient, before["head_ambient"] * 0.5, rtol=1e-6)
    np.testing.assert_allclose(m.vis.headlight.specular, before["head_specular"])  # untouched
    np.testing.assert_allclose(scene.data.light_xdir[1], m.light_dir[1])  # mj_forward ran


@pytest.mark.slow
def test_lights_are_restored_exactly_after_auto_exposure(start_scene):
    before = _snapshot(start_scene.model)
    lights = SceneLights(start_scene)
    renderer = SceneRenderer(start_scene)
    try:
        exposure = auto_exposure(renderer, "hover", lights, preview=(160, 90))
        assert 0.02 <= exposure <= 4.0
        np.testing.assert_allclose(start_scene.model.light_diffuse,
                                   before["light_diffuse"] * exposure, rtol=1e-6)
    finally:
        lights.restore()
        renderer.close()
    _assert_same(before, _snapshot(start_scene.model))
