"""Pieces of other proportions: the pool scene's piece meshes stretched per image, no rebuild.

Piece sets differ in more than colour: club sets are squatter or slimmer, some kings tower
over their queens. :func:`twin.datagen.proportions.draw_proportions` draws, for one image, a
set-wide width and height scale and a small further height scale per piece type (no MuJoCo
there, so that the data set's settings load without it); :class:`PieceShapes` stretches the
compiled model's piece meshes to them about each piece's base (so a piece still stands on its
square: its base stays at the body's origin), with the normals, bounding radii and boxes that
go with them, from the compiled vertices kept aside, and says which meshes changed, for the
renderer to upload again (:meth:`twin.datagen.frames.FrameRenderer.upload_meshes`). An image
without proportions puts every mesh back to its compiled shape, so images do not depend on the
ones made before them in the same process.

A width scale up to 1.1 keeps every base inside its square at the generator's offsets: their
limit leaves 2 mm to the square's edge, and the widest base (the king's 40 mm) grows by 2 mm
in radius at most.
"""

from __future__ import annotations

import mujoco
import numpy as np

from twin.core.transforms import quat_matrix
from twin.datagen.proportions import PIECE_MESHES


class PieceShapes:
    """Stretches a compiled model's piece meshes (see the module).

    Args:
        model: A scene's compiled model with the piece meshes of :data:`PIECE_MESHES`.
    """

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self._meshes = {}
        for name in PIECE_MESHES:
            mesh = model.mesh(name).id
            geoms = np.flatnonzero((model.geom_type == mujoco.mjtGeom.mjGEOM_MESH)
                                   & (model.geom_dataid == mesh))
            v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            n0, nn = model.mesh_normaladr[mesh], model.mesh_normalnum[mesh]
            g = int(geoms[0])  # a mesh's geoms all sit alike in their bodies
            self._meshes[name] = {
                "id": int(mesh), "geoms": geoms, "verts": slice(v0, v0 + nv),
                "normals": slice(n0, n0 + nn), "R": quat_matrix(model.geom_quat[g]),
                "t": model.geom_pos[g].astype(float).copy(),
                "v": model.mesh_vert[v0:v0 + nv].astype(float).copy(),
                "n": model.mesh_normal[n0:n0 + nn].astype(float).copy(),
                "rbound": model.geom_rbound[geoms].copy(), "aabb": model.geom_aabb[geoms].copy(),
            }
        self._current = {name: (1.0, 1.0) for name in PIECE_MESHES}

    def apply(self, proportions: dict[str, list[float]]) -> list[int]:
        """Give every piece mesh its proportions (missing: its compiled shape).

        Returns:
            The ids of the meshes that changed (to upload to a renderer again).
        """
        changed = []
        for name, mesh in self._meshes.items():
            w, h = (float(x) for x in proportions.get(name, (1.0, 1.0)))
            if (w, h) == self._current[name]:
                continue
            self._stretch(mesh, w, h)
            self._current[name] = (w, h)
            changed.append(mesh["id"])
        return changed

    def _stretch(self, mesh: dict, w: float, h: float) -> None:
        m, R, t = self.model, mesh["R"], mesh["t"]
        if (w, h) == (1.0, 1.0):
            m.mesh_vert[mesh["verts"]] = mesh["v"]
            m.mesh_normal[mesh["normals"]] = mesh["n"]
            m.geom_rbound[mesh["geoms"]] = mesh["rbound"]
            m.geom_aabb[mesh["geoms"]] = mesh["aabb"]
            return
        S = np.array([w, w, h])
        body = mesh["v"] @ R.T + t  # the vertices in the piece's body frame (base at z = 0)
        verts = (body * S - t) @ R  # stretched about the base, back in the mesh's frame
        normals = (mesh["n"] @ R.T) / S  # normals transform with the inverse scale
        normals /= np.linalg.norm(normals, axis=1, keepdims=True)
        m.mesh_vert[mesh["verts"]] = verts
        m.mesh_normal[mesh["normals"]] = normals @ R
        lo, hi = verts.min(axis=0), verts.max(axis=0)
        m.geom_rbound[mesh["geoms"]] = float(np.linalg.norm(verts, axis=1).max())
        m.geom_aabb[mesh["geoms"]] = np.concatenate([(lo + hi) / 2, (hi - lo) / 2])
