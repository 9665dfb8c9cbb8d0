"""MuJoCo materials and their textures as USD preview-surface materials.

One ``UsdPreviewSurface`` material per MuJoCo material (and one per colour of a geom without a
material), under ``/World/Looks``. MuJoCo's exporter makes one per geom (a hundred copies of
the Panda's white) and maps ``shininess`` to ``metallic``, which turns lacquered wood into
metal; here ``shininess`` becomes ``roughness = 1 - shininess`` (as its exporter does too),
``specular`` a grey specular colour, and ``metallic`` stays 0.

Each 2D texture is kept as PNG bytes (:attr:`Materials.textures`), which
:meth:`twin.scenes.usd.SceneStage.save` writes beside the USD file (or into the package) and
points the texture readers at; the board's print keeps the very bytes the MjSpec carries
(``board.png``, with its ArUco markers), so the USD and the MuJoCo scene show the same pixels.
A texture the spec generates (the floor's checker) is encoded from the compiled model. MuJoCo
multiplies a texture by its material's colour; the texture reader's ``scale`` does the same.
The texture-coordinate reader's ``varname`` is a string, as the shader's definition says
(MuJoCo's exporter writes a token, which OpenUSD's validators reject).
"""

from __future__ import annotations

import os
from pathlib import Path

import mujoco
import numpy as np
from pxr import Gf, Sdf, Tf, UsdGeom, UsdShade

from twin import images

#: Where the materials live in the stage.
LOOKS = "/World/Looks"
#: The texture-coordinate primvar every textured mesh carries (USD's customary name).
UV_PRIMVAR = "st"
#: MuJoCo's default geom colour: a geom left at it takes its material's colour.
DEFAULT_GEOM_RGBA = (0.5, 0.5, 0.5, 1.0)
#: PNG files start with these bytes.
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def geom_colour(model: mujoco.MjModel, geom: int) -> np.ndarray:
    """The RGBA MuJoCo draws a geom in: its own ``rgba`` if set (not MuJoCo's default grey),
    else its material's, as MJCF's reference says of ``geom/rgba``."""
    rgba = model.geom_rgba[geom]
    mat = model.geom_matid[geom]
    if mat >= 0 and np.allclose(rgba, DEFAULT_GEOM_RGBA):
        return model.mat_rgba[mat].copy()
    return rgba.copy()


class Materials:
    """Makes the stage's materials on demand and writes their textures.

    Args:
        stage: The stage being built.
        model: The compiled model.
        spec: The MjSpec it was compiled from (its in-memory assets hold the board's print), or
            None (every texture is then encoded from the model).

    Attributes:
        textures: File name -> PNG bytes of every texture a material uses.
        file_inputs: (texture reader's ``file`` input, file name) pairs, pointed at the written
            files by :meth:`twin.scenes.usd.SceneStage.save`.
    """

    def __init__(self, stage, model: mujoco.MjModel, spec: mujoco.MjSpec | None) -> None:
        self.stage = stage
        self.model = model
        self.spec = spec
        self.textures: dict[str, bytes] = {}
        self.file_inputs: list[tuple[UsdShade.Input, str]] = []
        self._texture_names: dict[int, str] = {}
        self._materials: dict[object, UsdShade.Material] = {}
        self._names: set[str] = set()
        UsdGeom.Scope.Define(stage, LOOKS)

    def for_geom(self, geom: int) -> UsdShade.Material:
        """Return the material a geom is drawn with (made on first use)."""
        mat = int(self.model.geom_matid[geom])
        rgba = geom_colour(self.model, geom)
        key = (mat, tuple(np.round(rgba, 4)))
        if key not in self._materials:
            self._materials[key] = self._make(mat, rgba)
        return self._materials[key]

    def _prim_name(self, mat: int, rgba: np.ndarray) -> str:
        if mat >= 0:
            name = Tf.MakeValidIdentifier(self.model.material(mat).name or f"material{mat}")
        else:
            name = "rgba_" + "".join(f"{round(float(c) * 255):02x}" for c in rgba)
        base, k = name, 1
        while name in self._names:
            name, k = f"{base}_{k}", k + 1
        self._names.add(name)
        return name

    def _make(self, mat: int, rgba: np.ndarray) -> UsdShade.Material:
        m = self.model
        path = Sdf.Path(LOOKS).AppendChild(self._prim_name(mat, rgba))
        material = UsdShade.Material.Define(self.stage, path)
        shader = UsdShade.Shader.Define(self.stage, path.AppendChild("surface"))
        shader.CreateIdAttr("UsdPreviewSurface")
        specular = float(m.mat_specular[mat]) if mat >= 0 else 0.5
        shininess = float(m.mat_shininess[mat]) if mat >= 0 else 0.5
        inputs = {"opacity": float(rgba[3]), "roughness": float(np.clip(1.0 - shininess, 0, 1)),
                  "metallic": 0.0, "useSpecularWorkflow": 1}
        for name, value in inputs.items():
            kind = Sdf.ValueTypeNames.Int if isinstance(value, int) else Sdf.ValueTypeNames.Float
            shader.CreateInput(name, kind).Set(value)
        shader.CreateInput("specularColor", Sdf.ValueTypeNames.Color3f).Set(
            Gf.Vec3f(specular, specular, specular))
        if mat >= 0 and m.mat_emission[mat] > 0:
            shader.CreateInput("emissiveColor", Sdf.ValueTypeNames.Color3f).Set(
                Gf.Vec3f(*(float(m.mat_emission[mat]) * rgba[:3])))
        colour = shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f)
        texture = self._texture(mat)
        if texture is None:
            colour.Set(Gf.Vec3f(*map(float, rgba[:3])))
        else:
            reader = self._texture_reader(path, texture, rgba)
            colour.ConnectToSource(reader.ConnectableAPI(), "rgb")
        material.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
        return material

    def _texture_reader(self, path: Sdf.Path, file_name: str, rgba: np.ndarray) -> UsdShade.Shader:
        st = UsdShade.Shader.Define(self.stage, path.AppendChild("st"))
        st.CreateIdAttr("UsdPrimvarReader_float2")
        st.CreateInput("varname", Sdf.ValueTypeNames.String).Set(UV_PRIMVAR)
        st.CreateOutput("result", Sdf.ValueTypeNames.Float2)
        reader = UsdShade.Shader.Define(self.stage, path.AppendChild("texture"))
        reader.CreateIdAttr("UsdUVTexture")
        file_input = reader.CreateInput("file", Sdf.ValueTypeNames.Asset)
        file_input.Set(Sdf.AssetPath(file_name))
        self.file_inputs.append((file_input, file_name))
        reader.CreateInput("sourceColorSpace", Sdf.ValueTypeNames.Token).Set("sRGB")
        for wrap in ("wrapS", "wrapT"):
            reader.CreateInput(wrap, Sdf.ValueTypeNames.Token).Set("repeat")
        reader.CreateInput("scale", Sdf.ValueTypeNames.Float4).Set(Gf.Vec4f(*map(float, rgba)))
        reader.CreateInput("st", Sdf.ValueTypeNames.Float2).ConnectToSource(
            st.ConnectableAPI(), "result")
        reader.CreateOutput("rgb", Sdf.ValueTypeNames.Float3)
        return reader

    def _texture(self, mat: int) -> str | None:
        """Keep a material's 2D colour texture (once); return its file name, or None."""
        if mat < 0:
            return None
        tex = int(self.model.mat_texid[mat, mujoco.mjtTextureRole.mjTEXROLE_RGB])
        if tex < 0 or self.model.tex_type[tex] != mujoco.mjtTexture.mjTEXTURE_2D:
            return None
        if tex not in self._texture_names:
            name = Tf.MakeValidIdentifier(self.model.texture(tex).name or f"texture{tex}")
            self.textures[f"{name}.png"] = self._png(tex)
            self._texture_names[tex] = f"{name}.png"
        return self._texture_names[tex]

    def _png(self, tex: int) -> bytes:
        """The texture's PNG: the spec's own file bytes if it has them, else the model's pixels."""
        name = self.model.texture(tex).name
        if self.spec is not None and name:
            source = self.spec.texture(name).file
            blob = self.spec.assets.get(source) if source else None
            if blob is None and source and os.path.isfile(source):
                blob = Path(source).read_bytes()
            if blob is not None and blob.startswith(_PNG_SIGNATURE):
                return blob
        m = self.model
        h, w, c = int(m.tex_height[tex]), int(m.tex_width[tex]), int(m.tex_nchannel[tex])
        start = int(m.tex_adr[tex])
        pixels = m.tex_data[start:start + h * w * c].reshape(h, w, c)
        return images.encode_png(images.rgb_to_bgr(np.ascontiguousarray(pixels[..., :3])))
