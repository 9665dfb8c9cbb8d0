"""A scene as USD: ``twin scene --usd/--usdz``, and the stage a recorded move animates.

MuJoCo ships a USD exporter (:mod:`mujoco.usd.exporter`). It renders an ``MjvScene`` frame by
frame into one flat list of geoms named ``None_id57_geom``, with every camera's lens fixed at
12 x 12 (whatever the MJCF's ``fovy``), the board's print squeezed to 0.48 of its texture, one
material per geom and no ``metersPerUnit`` (a viewer then takes centimetres); its files land in
``frames/frame_N.usd``. What serves is kept: its tessellation of round primitives
(:mod:`twin.scenes.usd_geometry`) and its light intensity convention. The rest is ours, so that
a researcher opening the file finds what the MJCF holds:

* ``/World`` (the default prim), Z up, metres (``metersPerUnit = 1``), the FEN in the layer's
  custom data;
* one ``Xform`` per body, named as in MuJoCo with ``/`` as the path separator
  (``/World/panda/link3``, ``/World/piece_Pe2``, ``/World/board``), holding the body's world
  pose (``translate`` and ``orient``), with its visible geoms (MuJoCo's default groups 0-2,
  not the collision shapes) as meshes that reference one prototype per surface
  (``/Prototypes``, abstract: sixteen pawns share one pawn);
* the materials (:mod:`twin.scenes.usd_materials`) with the board's print as a texture;
* every camera as a ``Camera`` in its body (the hand camera moves with the hand:
  ``/World/panda/hand/camera_hand``) whose focal length and apertures give the MJCF's field of
  view on the ZED2's sensor (:func:`camera_lens`), and the lights.

A recorded move (:mod:`twin.robot.usd_recorder`) writes the bodies' poses as time samples.
Physics (masses, joints, contacts, actuators) is not exported: docs/usd.md says what is not.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

import mujoco
import numpy as np
from pxr import Gf, Sdf, Tf, Usd, UsdGeom, UsdLux, UsdShade, UsdUtils

from twin import config
from twin.errors import OutputError
from twin.scenes.usd_geometry import geom_surface, prototype_key, write_mesh
from twin.scenes.usd_materials import Materials, geom_colour
from twin.scenes.usd_output import PACKAGE_SUFFIX, texture_folder

#: The default prim, and the abstract prim the geoms' surfaces are defined under.
WORLD = Sdf.Path("/World")
PROTOTYPES = Sdf.Path("/Prototypes")
#: Geom groups exported: what MuJoCo draws by default (collision shapes are group 3).
VISIBLE_GROUPS = (0, 1, 2)
#: USD measures lenses and filmbacks in tenths of a scene unit; the scene unit is the metre.
TENTHS_PER_METRE = 10.0
#: Light intensity (nits) times a light's diffuse colour, MuJoCo's exporter's convention.
LIGHT_INTENSITY = 10000.0


def prim_path(name: str, root: Sdf.Path = WORLD) -> Sdf.Path:
    """The USD path of a MuJoCo name: its ``/``-separated parts nested under ``root``."""
    path = root
    for part in name.split("/"):
        if part:
            path = path.AppendChild(Tf.MakeValidIdentifier(part))
    return path


def body_path(model: mujoco.MjModel, body: int) -> Sdf.Path:
    """The prim of a body (the world body's is ``/World`` itself)."""
    return WORLD if body == 0 else prim_path(model.body(body).name or f"body{body}")


def _local(name: str) -> str:
    return Tf.MakeValidIdentifier(name.rsplit("/", 1)[-1]) if name else ""


def camera_path(model: mujoco.MjModel, camera: int) -> Sdf.Path:
    """The prim of a camera: ``camera_NAME`` in its body's prim."""
    name = _local(model.camera(camera).name) or str(camera)
    return body_path(model, int(model.cam_bodyid[camera])).AppendChild(f"camera_{name}")


def camera_lens(model: mujoco.MjModel, camera: int) -> tuple[float, float, float]:
    """Return (focal length, horizontal aperture, vertical aperture) in tenths of a metre.

    The field of view is the model's (``fovy`` and the camera's resolution; a camera without one
    takes the off-screen buffer's aspect); the scale is the ZED2's sensor
    (:data:`twin.config.CAMERA_PIXEL_SIZE`), so the hand camera's lens is the real 2.12 mm on a
    3.84 x 2.16 mm filmback: ``focalLength / horizontalAperture * width`` is the
    intrinsics' ``fx`` in pixels (:class:`twin.config.CameraIntrinsics`).
    """
    width, height = (int(v) for v in model.cam_resolution[camera])
    if width <= 1 or height <= 1:
        width, height = model.vis.global_.offwidth, model.vis.global_.offheight
    f_px = 0.5 * height / math.tan(math.radians(model.cam_fovy[camera]) / 2)
    pitch = config.CAMERA_PIXEL_SIZE * TENTHS_PER_METRE
    return f_px * pitch, width * pitch, height * pitch


def _quat(wxyz: np.ndarray) -> Gf.Quatd:
    return Gf.Quatd(float(wxyz[0]), Gf.Vec3d(*map(float, wxyz[1:])))


def _set_local_pose(prim: Usd.Prim, pos: np.ndarray, quat: np.ndarray) -> None:
    xform = UsdGeom.Xformable(prim)
    xform.AddTranslateOp().Set(Gf.Vec3d(*map(float, pos)))
    xform.AddOrientOp(UsdGeom.XformOp.PrecisionDouble).Set(_quat(quat))


class SceneStage:
    """A compiled scene's bodies, geoms, materials, cameras and lights on a USD stage in memory.

    Poses are set afterwards: :meth:`set_poses` (a still scene) or :meth:`set_pose` per body
    and time code (a recording); :meth:`save` writes a layer or a package.

    Args:
        model: The compiled model.
        spec: Its MjSpec (for the textures' original bytes), or None.
        fen: The position, kept in the layer's custom data.
        groups: The geom groups to export.
    """

    def __init__(self, model: mujoco.MjModel, spec: mujoco.MjSpec | None = None, *,
                 fen: str | None = None, groups: tuple[int, ...] = VISIBLE_GROUPS) -> None:
        self.model = model
        self.stage = Usd.Stage.CreateInMemory()
        UsdGeom.SetStageUpAxis(self.stage, UsdGeom.Tokens.z)
        UsdGeom.SetStageMetersPerUnit(self.stage, UsdGeom.LinearUnits.meters)
        world = UsdGeom.Xform.Define(self.stage, WORLD).GetPrim()
        self.stage.SetDefaultPrim(world)
        layer = self.stage.GetRootLayer()
        layer.documentation = "chess-twin scene (MuJoCo twin of the OpenChessRobot)"
        if fen:
            layer.customLayerData = {"twin:fen": fen}
        self.stage.CreateClassPrim(PROTOTYPES)
        self.materials = Materials(self.stage, model, spec)
        self._prototypes: dict[tuple, Sdf.Path] = {}
        #: Geom id -> its prim, for every geom exported.
        self.geom_paths: dict[int, Sdf.Path] = {}
        self._ops: dict[int, tuple[UsdGeom.XformOp, UsdGeom.XformOp]] = {}
        for body in range(1, model.nbody):
            self._add_body(body)
        for geom in range(model.ngeom):
            # What MuJoCo draws: a geom of a shown group whose colour is not wholly transparent.
            if model.geom_group[geom] in groups and geom_colour(model, geom)[3] > 0:
                self._add_geom(geom)
        for camera in range(model.ncam):
            self._add_camera(camera)
        for light in range(model.nlight):
            self._add_light(light)

    # --------------------------------------------------------------------------------------
    def _child(self, parent: Sdf.Path, name: str) -> Sdf.Path:
        """A free child path of ``parent`` called ``name`` (``name_1``... if taken)."""
        path, k = parent.AppendChild(name), 1
        while self.stage.GetPrimAtPath(path):
            path, k = parent.AppendChild(f"{name}_{k}"), k + 1
        return path

    def _add_body(self, body: int) -> None:
        path = body_path(self.model, body)
        for prefix in path.GetPrefixes()[1:-1]:  # the name's groups: /World/panda
            if not self.stage.GetPrimAtPath(prefix):
                UsdGeom.Xform.Define(self.stage, prefix)
        xform = UsdGeom.Xform.Define(self.stage, path)
        self._ops[body] = (xform.AddTranslateOp(),
                           xform.AddOrientOp(UsdGeom.XformOp.PrecisionDouble))

    def _prototype(self, geom: int) -> Sdf.Path | None:
        key = prototype_key(self.model, geom)
        if key not in self._prototypes:
            surface = geom_surface(self.model, geom)
            if surface is None:
                return None
            if key[0] == "mesh":
                name = _local(self.model.mesh(key[1]).name) or f"mesh{key[1]}"
            else:
                name = mujoco.mjtGeom(key[0]).name.removeprefix("mjGEOM_").lower()
            path = self._child(PROTOTYPES, name)
            write_mesh(UsdGeom.Mesh.Define(self.stage, path), surface)
            self._prototypes[key] = path
        return self._prototypes[key]

    def _add_geom(self, geom: int) -> None:
        prototype = self._prototype(geom)
        if prototype is None:
            return
        m = self.model
        name = _local(m.geom(geom).name) or prototype.name
        path = self._child(body_path(m, int(m.geom_bodyid[geom])), name)
        prim = self.stage.DefinePrim(path, "Mesh")
        prim.GetReferences().AddInternalReference(prototype)
        _set_local_pose(prim, m.geom_pos[geom], m.geom_quat[geom])
        UsdShade.MaterialBindingAPI.Apply(prim).Bind(self.materials.for_geom(geom))
        self.geom_paths[geom] = path

    def _add_camera(self, camera: int) -> None:
        m = self.model
        usd_camera = UsdGeom.Camera.Define(self.stage, camera_path(m, camera))
        focal, h_aperture, v_aperture = camera_lens(m, camera)
        usd_camera.CreateFocalLengthAttr(focal)
        usd_camera.CreateHorizontalApertureAttr(h_aperture)
        usd_camera.CreateVerticalApertureAttr(v_aperture)
        extent = m.stat.extent
        usd_camera.CreateClippingRangeAttr(Gf.Vec2f(m.vis.map.znear * extent,
                                                    m.vis.map.zfar * extent))
        # MuJoCo's camera frame is USD's: looking along -z with y up.
        _set_local_pose(usd_camera.GetPrim(), m.cam_pos[camera], m.cam_quat[camera])

    def _add_light(self, light: int) -> None:
        m = self.model
        name = _local(m.light(light).name) or str(light)
        path = self._child(body_path(m, int(m.light_bodyid[light])), f"light_{name}")
        if m.light_type[light] == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL:
            usd_light = UsdLux.DistantLight.Define(self.stage, path)
        else:
            usd_light = UsdLux.SphereLight.Define(self.stage, path)
            usd_light.CreateRadiusAttr(float(max(m.light_bulbradius[light], 1e-3)))
            usd_light.CreateTreatAsPointAttr(False)
            if m.light_type[light] == mujoco.mjtLightType.mjLIGHT_SPOT:
                UsdLux.ShapingAPI.Apply(usd_light.GetPrim()).CreateShapingConeAngleAttr(
                    float(m.light_cutoff[light]))
        usd_light.CreateIntensityAttr(LIGHT_INTENSITY)
        usd_light.CreateNormalizeAttr(True)
        usd_light.CreateColorAttr(Gf.Vec3f(*map(float, np.clip(m.light_diffuse[light], 0, 1))))
        # USD's lights shine along their -z: turn -z onto MuJoCo's direction.
        turn = Gf.Rotation(Gf.Vec3d(0, 0, -1), Gf.Vec3d(*map(float, m.light_dir[light])))
        xform = UsdGeom.Xformable(usd_light.GetPrim())
        xform.AddTranslateOp().Set(Gf.Vec3d(*map(float, m.light_pos[light])))
        xform.AddOrientOp(UsdGeom.XformOp.PrecisionDouble).Set(turn.GetQuat())

    # --------------------------------------------------------------------------------------
    def set_pose(self, body: int, pos: np.ndarray, quat: np.ndarray,
                 time: float | None = None) -> None:
        """Set a body's world pose (position, quaternion w x y z), as a time sample at the time
        code ``time`` or, with None, as the value every time shows."""
        code = Usd.TimeCode.Default() if time is None else Usd.TimeCode(time)
        translate, orient = self._ops[body]
        translate.Set(Gf.Vec3d(*map(float, pos)), code)
        orient.Set(_quat(quat), code)

    def set_poses(self, data: mujoco.MjData) -> None:
        """Set every body's pose from the data (a still scene)."""
        for body in self._ops:
            self.set_pose(body, data.xpos[body], data.xquat[body])

    def set_time_range(self, end: float, fps: float) -> None:
        """Declare an animation from time code 0 to ``end``, ``fps`` time codes a second."""
        self.stage.SetStartTimeCode(0)
        self.stage.SetEndTimeCode(end)
        self.stage.SetTimeCodesPerSecond(fps)
        self.stage.SetFramesPerSecond(fps)

    def save(self, path: str | os.PathLike) -> Path:
        """Write a layer (``.usd``, ``.usda``, ``.usdc``; textures in :func:`texture_folder`) or
        a package (``.usdz``, textures inside); return the path.

        Raises:
            twin.errors.OutputError: If the file or the textures cannot be written.
        """
        out = Path(path)
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            if out.suffix.lower() == PACKAGE_SUFFIX:
                self._save_package(out)
            else:
                self._save_layer(out, out)
        except OSError as exc:
            raise OutputError(f"cannot write {out}: {exc.strerror or exc}") from None
        return out

    def _save_layer(self, out: Path, final: Path) -> None:
        textures = texture_folder(out)
        if self.materials.textures:
            textures.mkdir(exist_ok=True)
        for name, blob in self.materials.textures.items():
            (textures / name).write_bytes(blob)
        for file_input, name in self.materials.file_inputs:
            file_input.Set(Sdf.AssetPath(f"./{textures.name}/{name}"))
        tmp = out.with_name(f".{out.stem}.tmp-{os.getpid()}{out.suffix}")
        try:
            if not self.stage.GetRootLayer().Export(str(tmp)):
                raise OutputError(f"cannot write {final}: USD could not export the layer")
            os.replace(tmp, out)
        finally:
            tmp.unlink(missing_ok=True)

    def _save_package(self, out: Path) -> None:
        with tempfile.TemporaryDirectory(dir=out.parent, prefix=f".{out.stem}.tmp-") as tmp:
            layer = Path(tmp) / f"{out.stem}.usdc"
            self._save_layer(layer, out)
            package = Path(tmp) / out.name
            if not UsdUtils.CreateNewUsdzPackage(Sdf.AssetPath(str(layer)), str(package)):
                raise OutputError(f"cannot write {out}: USD could not make the package")
            os.replace(package, out)


def write_scene_usd(scene, path: str | os.PathLike) -> Path:
    """Write a built scene (:class:`twin.scenes.builder.TwinScene`) as it stands: a layer or a
    package by the path's suffix. Return the path.

    Raises:
        twin.errors.OutputError: If it cannot be written.
    """
    stage = SceneStage(scene.model, scene.spec, fen=scene.board.fen())
    stage.set_poses(scene.data)
    return stage.save(path)
