"""Classifiers for training (twin.train.models): every architecture, heads, local and ImageNet
weights, and the triton guard that keeps torch importable after a software render."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import torch

from twin.perception import networks
from twin.perception.errors import UnknownArchitectureError
from twin.train import models
from twin.train.errors import PretrainedWeightsError


@pytest.mark.parametrize("arch", networks.ARCHITECTURES)
def test_every_architecture_classifies_its_smallest_input(arch):
    a = networks.get_architecture(arch)
    model = models.build_model(arch, 12).eval()
    side = max(a.min_side, 64)
    with torch.inference_mode():
        out = model(torch.zeros(2, 3, side, side // 2 if side >= 150 else side))
    assert out.shape == (2, 12)
    head = models.head_parameters(model, arch)
    assert 0 < sum(p.numel() for p in head) < models.count_parameters(model)


def test_unknown_architecture():
    with pytest.raises(UnknownArchitectureError, match="resnet34"):
        networks.get_architecture("vgg11")
    with pytest.raises(UnknownArchitectureError):
        models.build_model("vgg11", 2)


def test_count_parameters_of_a_linear_layer():
    assert models.count_parameters(torch.nn.Linear(3, 2)) == 3 * 2 + 2


def test_local_pretrained_weights_load_all_but_the_head(tmp_path):
    donor = models.build_model("resnet18", 1000)
    path = tmp_path / "resnet18.pth"
    torch.save(donor.state_dict(), path)
    model = models.build_model("resnet18", 2, pretrained=str(path))
    assert torch.equal(model.conv1.weight, donor.conv1.weight)
    assert model.fc.out_features == 2
    with pytest.raises(PretrainedWeightsError, match="not found"):
        models.build_model("resnet18", 2, pretrained=str(tmp_path / "missing.pth"))
    (tmp_path / "junk.pth").write_bytes(b"not a torch file")
    with pytest.raises(PretrainedWeightsError, match="cannot read"):
        models.build_model("resnet18", 2, pretrained=str(tmp_path / "junk.pth"))


def test_imagenet_weights_offline_without_cache_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.setenv("TWIN_OFFLINE", "1")
    monkeypatch.setattr(torch.hub, "get_dir", lambda: str(tmp_path))
    with pytest.raises(PretrainedWeightsError, match="TWIN_OFFLINE"):
        models.build_model("resnet18", 2, pretrained="imagenet")


@pytest.mark.parametrize("first, build", [
    ("", "from twin.train.models import build_model"),
    ("import twin.train\n", "from twin.train.models import build_model"),
    ("", "from twin.perception.networks import build_network as build_model"),
], ids=["render-first", "twin.train-imported-before-the-render", "perception-networks"])
def test_training_imports_after_software_rendering(first, build):
    # Mesa's llvmpipe (MUJOCO_GL=egl on a CPU) and triton each carry an LLVM; importing torchvision
    # after a render used to crash the process. A fresh process renders, then trains a step.
    script = first + (
        "import mujoco\n"
        "m = mujoco.MjModel.from_xml_string(\"<mujoco><worldbody><geom size='1'/></worldbody></mujoco>\")\n"
        "r = mujoco.Renderer(m, 32, 32); d = mujoco.MjData(m); r.update_scene(d); r.render()\n"
        "import torch\n"
        f"{build}\n"
        "model = build_model('small_cnn', 2)\n"
        "model(torch.randn(2, 3, 48, 48)).sum().backward()\n"
        "print('trained after rendering')\n")
    env = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "trained after rendering" in done.stdout
