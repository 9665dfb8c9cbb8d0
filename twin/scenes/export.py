"""Writing a scene as a self-contained MJCF folder (``twin scene``)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from twin.errors import OutputError
from twin.scenes.builder import TwinScene


def export_scene(scene: TwinScene, out_dir: str | os.PathLike) -> Path:
    """Write the scene as a self-contained MJCF folder: ``scene.xml`` plus meshes and textures.

    The folder loads on its own with ``mujoco.MjModel.from_xml_path(out_dir / "scene.xml")``.

    Raises:
        OutputError: If the folder cannot be written.
    """
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / "assets").mkdir(exist_ok=True)
        spec = scene.spec.copy()
        for name, blob in scene.spec.assets.items():
            (out / "assets" / name).write_bytes(blob)
        for mesh in spec.meshes:
            if mesh.file:
                src = Path(mesh.file)
                if src.is_absolute():
                    shutil.copyfile(src, out / "assets" / src.name)
                    mesh.file = src.name
        spec.meshdir = "assets"
        spec.texturedir = "assets"
        xml = spec.to_xml()
        (out / "scene.xml").write_text(xml)
    except OSError as exc:
        raise OutputError(f"cannot write the scene to {out}: {exc.strerror or exc}") from None
    return out / "scene.xml"
