"""Tests of twin.scenes.export: a scene written as a self-contained MJCF folder."""

import mujoco
import numpy as np
import pytest

from twin.errors import OutputError
from twin.scenes.builder import piece_body_name
from twin.scenes.export import export_scene


def test_exported_mjcf_reloads_on_its_own(tmp_path, start_scene):
    xml = export_scene(start_scene, tmp_path / "scene")
    model = mujoco.MjModel.from_xml_path(str(xml))
    assert model.nbody == start_scene.model.nbody
    assert model.ngeom == start_scene.model.ngeom
    assert model.ncam == start_scene.model.ncam
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    body = piece_body_name("Ke1")
    assert np.allclose(data.body(body).xpos, start_scene.data.body(body).xpos, atol=1e-6)


def test_a_folder_that_cannot_be_made_is_an_output_error(tmp_path, start_scene):
    blocker = tmp_path / "file"
    blocker.write_text("kept")
    with pytest.raises(OutputError, match="cannot write the scene"):
        export_scene(start_scene, blocker / "scene")
    assert blocker.read_text() == "kept"
