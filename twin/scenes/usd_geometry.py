"""The surface of one MuJoCo geom as USD mesh data: points, faces, normals and texture coordinates.

:mod:`twin.scenes.usd` writes each distinct surface once (:func:`write_mesh`), as a prototype
that every geom showing it references (sixteen pawns share one pawn). The surfaces come from
three places:

* mesh geoms: the compiled model's own vertices, faces and normals (what MuJoCo draws);
* spheres, ellipsoids, cylinders and capsules: MuJoCo's USD exporter's tessellation
  (:func:`mujoco.usd.shapes.mesh_factory`, which takes an ``MjvGeom``'s sizes), centred on its
  bounding box (the exporter centres it on the mean of its vertices, which the repeated vertex
  closing each ring pulls off centre along x: by 4 % of the radius at 16 segments);
* boxes and planes: ours. MuJoCo's box shares eight corners between its faces (smooth normals
  round its edges) and its 2D texture coordinates are the corners' metres, so the board's print
  covered 0.48 of the texture and showed one marker of four.

A 2D texture lies on a primitive as MuJoCo's renderer lays it (object-linear texture generation
in the geom's x-y plane, see :func:`planar_uv`): on the board's top face the print's first row is
at +y (rank 8) and its first column at -x (the a-file), as :mod:`twin.assets.board` draws it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco.usd import shapes
from pxr import Sdf, UsdGeom, Vt

from twin.scenes.usd_materials import UV_PRIMVAR

#: Segments round a tessellated sphere, cylinder or capsule (MuJoCo's exporter uses 100: a
#: 20,000-point sphere). No geom the twin shows is one; the data generator's props may be.
RESOLUTION = 32
#: Half extent (m) given to an infinite plane (MuJoCo's size 0).
INFINITE_PLANE = 50.0


@dataclass
class MeshData:
    """A surface in the geom's frame, in USD's terms.

    Attributes:
        points: (N, 3) vertices.
        counts: Vertices of each face.
        indices: The faces' vertex indices, face after face.
        normals: Normals, or None (the renderer computes them).
        normal_indices: Per face-vertex index into ``normals`` (faceVarying), or None when
            ``normals`` has one entry per face (uniform).
        uv: (M, 2) texture coordinates (USD's: t = 0 at the image's bottom row), or None.
        uv_indices: Per face-vertex index into ``uv``, or None when ``uv`` is per point.
        double_sided: Whether the faces' winding is unknown (render both sides).
    """

    points: np.ndarray
    counts: np.ndarray
    indices: np.ndarray
    normals: np.ndarray | None = None
    normal_indices: np.ndarray | None = None
    uv: np.ndarray | None = None
    uv_indices: np.ndarray | None = None
    double_sided: bool = False


def texture_scale(model: mujoco.MjModel, geom: int) -> tuple[float, float] | None:
    """Return the texture's repeats per metre along the geom's x and y, or None (no 2D texture).

    Without ``texuniform`` the material's ``texrepeat`` counts repeats across the whole geom
    (the board's print once over its 0.48 m); with it, repeats per metre.
    """
    mat = model.geom_matid[geom]
    if mat < 0:
        return None
    tex = model.mat_texid[mat, mujoco.mjtTextureRole.mjTEXROLE_RGB]
    if tex < 0 or model.tex_type[tex] != mujoco.mjtTexture.mjTEXTURE_2D:
        return None
    repeat = model.mat_texrepeat[mat]
    if model.mat_texuniform[mat]:
        return float(repeat[0]), float(repeat[1])
    size = _planar_extent(model, geom)
    return float(repeat[0] / (2 * size[0])), float(repeat[1] / (2 * size[1]))


def planar_uv(points: np.ndarray, scale: tuple[float, float]) -> np.ndarray:
    """Texture coordinates of MuJoCo's object-linear mapping, in USD's convention.

    MuJoCo's renderer sets ``s = 0.5 + x sx`` and ``t_gl = 0.5 - y sy`` with the texture's first
    row at ``t_gl = 0``; USD's ``t`` counts from the image's bottom row, ``t = 1 - t_gl``.
    """
    return np.stack([0.5 + points[:, 0] * scale[0], 0.5 + points[:, 1] * scale[1]], axis=1)


def _planar_extent(model: mujoco.MjModel, geom: int) -> np.ndarray:
    size = model.geom_size[geom]
    if model.geom_type[geom] == mujoco.mjtGeom.mjGEOM_PLANE:
        return np.where(size[:2] > 0, size[:2], INFINITE_PLANE)
    if model.geom_type[geom] in (mujoco.mjtGeom.mjGEOM_BOX, mujoco.mjtGeom.mjGEOM_ELLIPSOID):
        return size[:2]
    return np.array([size[0], size[0]])  # round shapes: the radius


# Each face of a box: its outward axis and sign, and two tangents whose cross product is the
# outward normal, so that the corners below run counter-clockwise seen from outside (USD's
# default right-handed orientation).
_BOX_FACES = ((2, 1, 0, 1), (2, -1, 1, 0), (0, 1, 1, 2), (0, -1, 2, 1), (1, 1, 2, 0), (1, -1, 0, 2))
_CORNERS = ((-1, -1), (1, -1), (1, 1), (-1, 1))


def box(half: np.ndarray, scale: tuple[float, float] | None) -> MeshData:
    """A box of half sizes ``half``: four corners a face, so every face shades flat."""
    points, normals = [], []
    for axis, sign, u, v in _BOX_FACES:
        normal = np.zeros(3)
        normal[axis] = sign
        normals.append(normal)
        for cu, cv in _CORNERS:
            p = normal * half
            p[u], p[v] = cu * half[u], cv * half[v]
            points.append(p)
    points = np.array(points)
    return MeshData(points, np.full(6, 4), np.arange(24), np.array(normals),
                    uv=planar_uv(points, scale) if scale else None)


def plane(half: np.ndarray, scale: tuple[float, float] | None) -> MeshData:
    """MuJoCo's plane: one upward face in the geom's x-y plane."""
    points = np.array([[cu * half[0], cv * half[1], 0.0] for cu, cv in _CORNERS])
    return MeshData(points, np.array([4]), np.arange(4), np.array([[0.0, 0.0, 1.0]]),
                    uv=planar_uv(points, scale) if scale else None)


def round_shape(kind: int, size: np.ndarray, scale: tuple[float, float] | None) -> MeshData:
    """A sphere, ellipsoid, cylinder or capsule of the model's ``geom_size``, tessellated by
    MuJoCo's exporter; z is the axis of a cylinder or capsule."""
    g = mujoco.mjtGeom
    if kind == g.mjGEOM_SPHERE:
        size = np.full(3, size[0])
    elif kind in (g.mjGEOM_CYLINDER, g.mjGEOM_CAPSULE):  # model (r, h/2), MjvGeom (r, r, h/2)
        size = np.array([size[0], size[0], size[1]])
    config = shapes.mesh_config_generator("geom", kind, np.asarray(size, dtype=float))
    _, triangle_mesh = shapes.mesh_factory(config, None, resolution=RESOLUTION)
    points = np.asarray(triangle_mesh.vertices, dtype=float)
    points = points - (points.min(axis=0) + points.max(axis=0)) / 2
    faces = np.asarray(triangle_mesh.triangles, dtype=int)
    return MeshData(points, np.full(len(faces), 3), faces.ravel(),
                    uv=planar_uv(points, scale) if scale else None, double_sided=True)


def mesh_surface(model: mujoco.MjModel, mesh: int) -> MeshData:
    """A mesh asset as the compiled model holds it: vertices, triangles, per-corner normals."""
    v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    f0, nf = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
    n0, nn = model.mesh_normaladr[mesh], model.mesh_normalnum[mesh]
    data = MeshData(model.mesh_vert[v0:v0 + nv].astype(float), np.full(nf, 3),
                    model.mesh_face[f0:f0 + nf].ravel().astype(int),
                    model.mesh_normal[n0:n0 + nn].astype(float),
                    model.mesh_facenormal[f0:f0 + nf].ravel().astype(int))
    t0, nt = model.mesh_texcoordadr[mesh], model.mesh_texcoordnum[mesh]
    # MuJoCo's v counts from the image's first row, USD's t from its last. (No mesh of the
    # twin's scenes is textured: this is read as MuJoCo documents it, not exercised.)
    if t0 >= 0 and nt > 0:
        uv = model.mesh_texcoord[t0:t0 + nt].astype(float)
        data.uv = np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1)
        data.uv_indices = model.mesh_facetexcoord[f0:f0 + nf].ravel().astype(int)
    return data


def _vec3f(values: np.ndarray) -> Vt.Vec3fArray:
    return Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(values, dtype=np.float32))


def _ints(values: np.ndarray) -> Vt.IntArray:
    return Vt.IntArray.FromNumpy(np.ascontiguousarray(values, dtype=np.int32))


def prototype_key(model: mujoco.MjModel, geom: int) -> tuple:
    """What makes two geoms' surfaces the same: the mesh, or the shape, size and texture scale."""
    kind = int(model.geom_type[geom])
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        return ("mesh", int(model.geom_dataid[geom]))
    scale = texture_scale(model, geom)
    return (kind, tuple(np.round(model.geom_size[geom], 9)),
            None if scale is None else tuple(np.round(scale, 9)))


def geom_surface(model: mujoco.MjModel, geom: int) -> MeshData | None:
    """Return a geom's surface in its own frame, or None for a kind USD gets none of (height
    fields, signed distance fields: the twin's scenes have neither)."""
    kind = model.geom_type[geom]
    size = model.geom_size[geom]
    scale = texture_scale(model, geom)
    g = mujoco.mjtGeom
    if kind == g.mjGEOM_MESH:
        return mesh_surface(model, int(model.geom_dataid[geom]))
    if kind == g.mjGEOM_BOX:
        return box(size.copy(), scale)
    if kind == g.mjGEOM_PLANE:
        return plane(_planar_extent(model, geom), scale)
    if kind in (g.mjGEOM_SPHERE, g.mjGEOM_ELLIPSOID, g.mjGEOM_CYLINDER, g.mjGEOM_CAPSULE):
        return round_shape(int(kind), size, scale)
    return None


def write_mesh(mesh: UsdGeom.Mesh, surface: MeshData) -> None:
    """Author a surface on a USD mesh: points, faces, extent, normals and texture coordinates
    (the ``st`` primvar the materials read)."""
    points = np.asarray(surface.points, dtype=float)
    mesh.CreatePointsAttr(_vec3f(points))
    mesh.CreateFaceVertexCountsAttr(_ints(surface.counts))
    mesh.CreateFaceVertexIndicesAttr(_ints(surface.indices))
    mesh.CreateExtentAttr(_vec3f(np.stack([points.min(axis=0), points.max(axis=0)])))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    if surface.double_sided:
        mesh.CreateDoubleSidedAttr(True)
    primvars = UsdGeom.PrimvarsAPI(mesh)
    if surface.normals is not None:
        indexed = surface.normal_indices is not None
        normals = primvars.CreatePrimvar(
            "normals", Sdf.ValueTypeNames.Normal3fArray,
            UsdGeom.Tokens.faceVarying if indexed else UsdGeom.Tokens.uniform)
        normals.Set(_vec3f(surface.normals))
        if indexed:
            normals.SetIndices(_ints(surface.normal_indices))
    if surface.uv is not None:
        indexed = surface.uv_indices is not None
        uv = primvars.CreatePrimvar(
            UV_PRIMVAR, Sdf.ValueTypeNames.TexCoord2fArray,
            UsdGeom.Tokens.faceVarying if indexed else UsdGeom.Tokens.vertex)
        uv.Set(Vt.Vec2fArray.FromNumpy(np.ascontiguousarray(surface.uv, dtype=np.float32)))
        if indexed:
            uv.SetIndices(_ints(surface.uv_indices))
