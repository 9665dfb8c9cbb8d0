"""Tests of twin.scenes.usd (with usd_geometry, usd_materials, usd_output): ``twin scene --usd``.

One scene is written once, through the command line, as a layer (into a folder that does not
exist yet) and as a package; the tests open the files with pxr and hold them against the MuJoCo
scene the command built and against twin.config.
"""

from __future__ import annotations

import zipfile
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom, UsdShade

from twin import board_geometry, config
from twin.cli import EXIT_ERROR, main

FEN = "4k3/8/8/8/8/8/4P3/4K3 w - - 0 1"
PANDA_LINKS = [f"link{i}" for i in range(8)] + ["hand", "left_finger", "right_finger"]


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> SimpleNamespace:
    """``twin scene --usd --usdz``, with the scene it built (a spy on build_scene)."""
    from twin.scenes import builder

    out = tmp_path_factory.mktemp("usd")
    layer, package = out / "new" / "folder" / "scene.usd", out / "scene.usdz"
    built = []
    real = builder.build_scene
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(builder, "build_scene", lambda cfg: built.append(real(cfg)) or built[-1])
        assert main(["scene", "--fen", FEN, "--usd", str(layer), "--usdz", str(package)]) == 0
    return SimpleNamespace(scene=built[0], layer=layer, package=package,
                           stage=Usd.Stage.Open(str(layer)))


def _world(stage: Usd.Stage, path) -> tuple[np.ndarray, np.ndarray]:
    """A prim's world (position, rotation matrix), from USD's row-vector matrix."""
    m = UsdGeom.Xformable(stage.GetPrimAtPath(path)).ComputeLocalToWorldTransform(
        Usd.TimeCode.Default())
    return np.array(m.ExtractTranslation()), np.array(m.ExtractRotationMatrix()).T


@pytest.mark.slow
def test_the_stage_is_z_up_in_metres_with_the_position(exported) -> None:
    stage = exported.stage
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetDefaultPrim().GetPath() == "/World"
    assert stage.GetRootLayer().customLayerData["twin:fen"] == FEN


@pytest.mark.slow
@pytest.mark.parametrize("which", ["layer", "package"])
def test_the_files_pass_openusds_validators(exported, which) -> None:
    """Every validator pxr registers: stage metadata, shader types, material bindings,
    references, the usdz package's rules."""
    from pxr import UsdValidation

    registry = UsdValidation.ValidationRegistry()
    context = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators())
    errors = context.Validate(Usd.Stage.Open(str(getattr(exported, which))))
    assert [e.GetMessage() for e in errors] == []


@pytest.mark.slow
def test_board_pieces_and_the_pandas_links_are_named_prims(exported) -> None:
    stage, model = exported.stage, exported.scene.model
    for path in ["/World/board", "/World/piece_Pe2", "/World/piece_Ke1", "/World/piece_ke8"]:
        assert stage.GetPrimAtPath(path).IsA(UsdGeom.Xform), path
    for link in PANDA_LINKS:
        prim = stage.GetPrimAtPath(f"/World/panda/{link}")
        assert prim.IsA(UsdGeom.Xform) and any(c.IsA(UsdGeom.Mesh) for c in prim.GetChildren())
    pawn = UsdGeom.Mesh(stage.GetPrimAtPath("/World/piece_Pe2/piece_Pe2_visual"))
    assert len(pawn.GetPointsAttr().Get()) == model.mesh_vertnum[model.mesh("pawn").id]
    # The prototypes are abstract: a renderer's traversal sees each geom once, no template.
    assert not any(p.GetPath().HasPrefix("/Prototypes") for p in stage.Traverse())


@pytest.mark.slow
def test_every_geom_stands_where_mujoco_puts_it(exported) -> None:
    from twin.scenes.usd import SceneStage

    scene = exported.scene
    paths = SceneStage(scene.model, scene.spec).geom_paths  # the same names as the file's
    collision = [g for g in range(scene.model.ngeom) if scene.model.geom_group[g] == 3]
    assert paths and not set(collision) & set(paths)
    for geom, path in paths.items():
        pos, rot = _world(exported.stage, path)
        np.testing.assert_allclose(pos, scene.data.geom_xpos[geom], atol=1e-6, err_msg=str(path))
        np.testing.assert_allclose(rot, scene.data.geom_xmat[geom].reshape(3, 3), atol=1e-6)


@pytest.mark.slow
def test_the_hand_camera_carries_the_zed2_intrinsics(exported) -> None:
    stage, scene = exported.stage, exported.scene
    prim = stage.GetPrimAtPath("/World/panda/hand/camera_hand")
    camera = UsdGeom.Camera(prim)
    focal = camera.GetFocalLengthAttr().Get()
    h_aperture = camera.GetHorizontalApertureAttr().Get()
    v_aperture = camera.GetVerticalApertureAttr().Get()
    k = config.CameraIntrinsics()
    assert focal * k.width / h_aperture == pytest.approx(k.fx, rel=1e-6)
    assert focal * k.height / v_aperture == pytest.approx(k.fy, rel=1e-6)
    # Tenths of a scene unit on a metre stage: the ZED2's 2.12 mm lens is 0.0212.
    assert focal / 10 == pytest.approx(k.fx * config.CAMERA_PIXEL_SIZE, rel=1e-6)
    assert focal / 10 * 1000 == pytest.approx(2.12, abs=0.005)
    gf = camera.GetCamera(Usd.TimeCode.Default())
    assert gf.GetFieldOfView(Gf.Camera.FOVVertical) == pytest.approx(config.CAMERA_FOVY_DEG)
    assert gf.GetFieldOfView(Gf.Camera.FOVHorizontal) == pytest.approx(k.fovx_deg, rel=1e-6)
    cam = scene.model.camera("panda/hand").id
    pos, rot = _world(stage, prim.GetPath())
    np.testing.assert_allclose(pos, scene.data.cam_xpos[cam], atol=1e-6)
    np.testing.assert_allclose(rot, scene.data.cam_xmat[cam].reshape(3, 3), atol=1e-6)


def _board_texture(stage: Usd.Stage) -> tuple[UsdGeom.Mesh, str]:
    """The board's mesh and the resolved path of its material's texture."""
    prim = stage.GetPrimAtPath("/World/board/board")
    material, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()
    reader = UsdShade.Shader(material.GetPrim().GetChild("texture"))
    asset = reader.GetInput("file").Get()
    return UsdGeom.Mesh(prim), asset.resolvedPath


@pytest.mark.slow
def test_the_board_print_is_the_specs_texture_file(exported) -> None:
    _, resolved = _board_texture(exported.stage)
    assert Path(resolved).is_file() and Path(resolved).parent.name == "scene_textures"
    assert Path(resolved).read_bytes() == exported.scene.spec.assets["board.png"]


@pytest.mark.slow
def test_the_package_holds_the_layer_and_its_textures(exported) -> None:
    with zipfile.ZipFile(exported.package) as package:
        names = package.namelist()
        assert names[0] == "scene.usdc"  # a package's first file is its root layer
        print_name = next(n for n in names if n.endswith("board.png"))
        assert package.read(print_name) == exported.scene.spec.assets["board.png"]
    stage = Usd.Stage.Open(str(exported.package))
    assert stage.GetPrimAtPath("/World/panda/hand/camera_hand").IsA(UsdGeom.Camera)
    _, resolved = _board_texture(stage)
    assert resolved.startswith(str(exported.package)) and print_name in resolved


@pytest.mark.slow
def test_the_markers_of_the_texture_land_where_config_puts_them(exported) -> None:
    """Detect the ArUco markers in the board's texture file, carry their corners through the
    board mesh's texture coordinates onto the board in the world, and compare with config."""
    from twin.assets.board import aruco_dictionary

    stage = exported.stage
    mesh, resolved = _board_texture(stage)
    image = cv2.imread(resolved, cv2.IMREAD_GRAYSCALE)
    pad = 64  # OpenCV misses markers this near an image's edge without a white surround
    framed = cv2.copyMakeBorder(image, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255)
    corners, ids, _ = cv2.aruco.ArucoDetector(aruco_dictionary()).detectMarkers(framed)
    assert sorted(np.ravel(ids)) == sorted(config.MARKER_IDS.values())
    # The top face: its four corners' points and texture coordinates give the affine map
    # texture -> board-local (x, y) that a renderer applies.
    points = np.array(mesh.GetPointsAttr().Get())
    st = np.array(UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st").Get())
    top_z = points[:, 2].max()
    top = points[:, 2] == top_z
    fit, *_ = np.linalg.lstsq(np.column_stack([st[top], np.ones(top.sum())]), points[top, :2],
                              rcond=None)
    height, width = image.shape
    local_to_world = UsdGeom.Xformable(mesh).ComputeLocalToWorldTransform(Usd.TimeCode.Default())
    for marker, found in zip(np.ravel(ids), corners):
        pixels = found.reshape(4, 2) - pad + 0.5  # OpenCV counts from pixel centres
        tex = np.column_stack([pixels[:, 0] / width, 1 - pixels[:, 1] / height])
        xy = np.column_stack([tex, np.ones(4)]) @ fit
        world = [np.array(local_to_world.Transform(Gf.Vec3d(*map(float, (x, y, top_z)))))
                 for x, y in xy]
        expected = board_geometry.board_to_world(
            board_geometry.marker_corners_board(int(marker)), config.BoardPose())
        np.testing.assert_allclose(world, expected, atol=3e-4, err_msg=f"marker {marker}")


@pytest.fixture
def no_scene(monkeypatch):
    from twin.scenes import builder

    def refuse(*args, **kwargs):
        raise AssertionError("the scene was built before the arguments were checked")

    monkeypatch.setattr(builder, "build_scene", refuse)


@pytest.mark.parametrize("argv, words", [
    (["scene", "--fen", FEN], "needs an output"),
    (["scene", "--usd", "{d}/s.usdz"], "use --usdz"),
    (["scene", "--usd", "{d}/s.obj"], ".usd, .usda, .usdc"),
    (["scene", "--usdz", "{d}/s.usd"], "must name a .usdz"),
    (["scene", "--usd", "{d}"], "must name a .usd"),
    (["scene", "--usd", "{d}/folder.usd"], "it is a directory"),
    (["scene", "--usd", "{d}/kept.txt/s.usd"], "not a writable directory"),
    (["scene", "--usdz", "{d}/kept.txt/s.usdz"], "not a writable directory"),
    (["scene", "--usd", "/proc/twin_test/s.usd"], "cannot write"),
    (["scene", "--usd", "{d}/kept.usd"], "it is a file"),  # kept_textures is a file
    (["scene", "--out", "{d}/kept.txt", "--usd", "{d}/s.usd"], "cannot write into"),
])
def test_bad_usd_outputs_are_one_line_before_the_scene(argv, words, tmp_path, no_scene,
                                                       capsys) -> None:
    (tmp_path / "kept.txt").write_text("kept\n")
    (tmp_path / "kept_textures").write_text("kept\n")
    (tmp_path / "folder.usd").mkdir()
    status = main([a.format(d=tmp_path) for a in argv])
    err = capsys.readouterr().err
    assert status == EXIT_ERROR, err
    assert err.startswith("twin: error: ") and err.count("\n") == 1 and words in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["folder.usd", "kept.txt",
                                                           "kept_textures"]
    assert (tmp_path / "kept.txt").read_text() == "kept\n"
