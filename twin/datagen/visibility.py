"""How much of each piece an image shows: visible pixels over the pixels it would cover alone.

The visible pixels of a piece come from the segmentation render. The pixels it would cover
with nothing in front of it are estimated without another render: a piece is cut into
horizontal slabs, the convex hull of each slab (exact for the solids of revolution that most
pieces are, slightly generous for the knight's head) is projected through the camera and
filled, and the union is the piece's silhouette. Of that silhouette, the pixels that show
something nearer the camera (a piece on a square nearer the camera, the robot, a distractor)
or lie outside the image count as hidden; pixels that show the board or the background are
where the hulls overshoot and are ignored. So

    visibility = visible / (visible + hidden)

is 1 for a piece in full view and falls towards 0 as it is covered. The exact ratio, with an
extra segmentation render of each piece alone (:func:`exact_unoccluded_px`), is kept for tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import mujoco
import numpy as np

from twin.core.transforms import quat_matrix
from twin.datagen.frames import OCCLUDER
from twin.perception.projection import project_points, world_to_camera
from twin.scenes.builder import piece_body_name
from twin.scenes.placement import Placement

#: Slabs per piece and the most hull points kept per slab outline.
SLABS = 12
HULL_POINTS = 24
#: Margin (px) around a piece's projected silhouette within which its pixels are counted.
ROI_MARGIN = 4


def _mesh_in_body(model: mujoco.MjModel, geom_id: int) -> tuple[np.ndarray, np.ndarray]:
    mesh = model.geom_dataid[geom_id]
    v0, nv = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
    f0, nf = model.mesh_faceadr[mesh], model.mesh_facenum[mesh]
    verts = model.mesh_vert[v0:v0 + nv].astype(float)
    faces = model.mesh_face[f0:f0 + nf]
    R = quat_matrix(model.geom_quat[geom_id])
    return verts @ R.T + model.geom_pos[geom_id], faces


def _outline(points_xy: np.ndarray) -> np.ndarray:
    hull = cv2.convexHull(points_xy.astype(np.float32)).reshape(-1, 2)
    if len(hull) > HULL_POINTS:
        hull = hull[np.linspace(0, len(hull) - 1, HULL_POINTS).astype(int)]
    return hull.astype(float)


def slab_prisms(verts: np.ndarray, faces: np.ndarray, slabs: int = SLABS) -> np.ndarray:
    """Cut a mesh (body frame, z up) into horizontal slabs; return each slab's hull prism.

    Each slab's convex hull outline (the hull of its vertices and of the mesh edges' crossings
    of its two planes) is put at both planes.

    Returns:
        (slabs, 2 * HULL_POINTS, 3) points: the outline at the slab's bottom, then at its top
        (outlines with fewer points repeat their last point).
    """
    z = verts[:, 2]
    levels = np.linspace(z.min(), z.max(), slabs + 1)
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    a, b = verts[edges[:, 0]], verts[edges[:, 1]]
    crossings = []
    for c in levels:
        cross = (a[:, 2] - c) * (b[:, 2] - c) < 0
        t = (c - a[cross, 2]) / (b[cross, 2] - a[cross, 2])
        crossings.append(a[cross] + t[:, None] * (b[cross] - a[cross]))
    prisms = np.zeros((slabs, 2 * HULL_POINTS, 3))
    for i in range(slabs):
        inside = verts[(z >= levels[i]) & (z <= levels[i + 1])]
        pts = np.concatenate([inside, crossings[i], crossings[i + 1]])
        outline = _outline(pts[:, :2]) if len(pts) >= 3 else np.zeros((1, 2))
        outline = np.concatenate([outline, np.repeat(outline[-1:], HULL_POINTS - len(outline), 0)])
        prisms[i, :HULL_POINTS, :2] = outline
        prisms[i, HULL_POINTS:, :2] = outline
        prisms[i, :HULL_POINTS, 2] = levels[i]
        prisms[i, HULL_POINTS:, 2] = levels[i + 1]
    return prisms


@dataclass
class Visibility:
    """Per-square visibility of the pieces of one image (index: python-chess square).

    Attributes:
        visible_px: Pixels of the piece in the segmentation (0 for empty squares).
        hidden_px: Pixels of its silhouette covered by something nearer, or outside the image.
        ratio: ``visible / (visible + hidden)``; NaN for empty squares.
        bbox: (x, y, w, h) of its visible pixels; zeros if none.
    """

    visible_px: np.ndarray
    hidden_px: np.ndarray
    ratio: np.ndarray
    bbox: np.ndarray


class VisibilityEstimator:
    """Estimates piece visibility from a label map (:mod:`twin.datagen.frames`).

    Args:
        model: The pool scene's model.
        body_names: Body names of every pool piece.
    """

    def __init__(self, model: mujoco.MjModel, body_names: list[str]):
        self._base: dict[str, np.ndarray] = {}  # mesh name -> its compiled shape's prisms
        self._mesh_of: dict[str, str] = {}
        self._prisms: dict[str, np.ndarray] = {}
        for body in body_names:
            geom = model.geom(f"{body}_visual").id
            mesh = model.mesh(int(model.geom_dataid[geom])).name
            if mesh not in self._base:
                self._base[mesh] = slab_prisms(*_mesh_in_body(model, geom))
            self._mesh_of[body] = mesh
            self._prisms[body] = self._base[mesh]
        self._scale: dict[str, list[float]] = {}

    def stretch(self, proportions: dict[str, list[float]]) -> None:
        """Stretch the prisms as :class:`twin.datagen.piece_stretch.PieceShapes` stretches the
        meshes (mesh name -> [width, height] about the base; missing: as compiled)."""
        if proportions == self._scale:
            return
        scaled = {}
        for mesh, prisms in self._base.items():
            w, h = proportions.get(mesh, (1.0, 1.0))
            scaled[mesh] = prisms * np.array([w, w, h]) if (w, h) != (1.0, 1.0) else prisms
        self._prisms = {body: scaled[mesh] for body, mesh in self._mesh_of.items()}
        self._scale = dict(proportions)

    def estimate(self, labels: np.ndarray, placements: list[Placement], data: mujoco.MjData,
                 K: np.ndarray, T_world_cam: np.ndarray) -> Visibility:
        """Return the visibility of every piece on the board.

        Args:
            labels: (H, W) label map: square + 1 for piece pixels, :data:`~twin.datagen.frames.OCCLUDER`
                for occluders, 0 otherwise.
            placements: The pieces on the board (pool body names and squares).
            data: The scene's data (piece poses).
            K: Camera intrinsics.
            T_world_cam: Camera pose.
        """
        height, width = labels.shape
        visible = np.zeros(64, np.int64)
        hidden = np.zeros(64, np.int64)
        bbox = np.zeros((64, 4), np.int32)
        if not placements:
            return Visibility(visible, hidden, np.full(64, np.nan), bbox)
        bodies = [piece_body_name(p.name) for p in placements]
        prisms = np.stack([self._prisms[b] for b in bodies])  # (n, slabs, 2k, 3)
        xpos = np.stack([data.body(b).xpos for b in bodies])
        xmat = np.stack([data.body(b).xmat.reshape(3, 3) for b in bodies])
        world = np.einsum("nij,nskj->nski", xmat, prisms) + xpos[:, None, None, :]
        px = project_points(world, K, T_world_cam)
        depth = world_to_camera(world.mean(axis=(1, 2)), T_world_cam)[:, 2]
        nearer = np.zeros(256, bool)  # labels of what lies nearer than the piece at hand
        nearer[OCCLUDER] = True
        for k in np.argsort(depth, kind="stable"):
            sq = placements[k].square
            visible[sq], hidden[sq], bbox[sq] = self._count(labels, px[k], nearer, sq + 1,
                                                            width, height)
            nearer[sq + 1] = True
        ratio = np.full(64, np.nan)
        occupied = [p.square for p in placements]
        total = visible[occupied] + hidden[occupied]
        ratio[occupied] = np.where(total > 0, visible[occupied] / np.maximum(total, 1), 0.0)
        return Visibility(visible, hidden, ratio, bbox)

    @staticmethod
    def _count(labels: np.ndarray, px: np.ndarray, nearer: np.ndarray, label: int, width: int,
               height: int) -> tuple[int, int, np.ndarray]:
        """Return (visible, hidden, bbox) of one piece from its projected slab prisms."""
        pts = px.reshape(-1, 2)
        if not np.all(np.isfinite(pts)):
            return 0, 0, np.zeros(4, np.int32)
        x0, y0 = np.floor(pts.min(axis=0)).astype(int) - ROI_MARGIN
        x1, y1 = np.ceil(pts.max(axis=0)).astype(int) + ROI_MARGIN + 1
        mask = np.zeros((y1 - y0, x1 - x0), np.uint8)
        for slab in px:
            hull = cv2.convexHull(np.round((slab - (x0, y0)) * 16).astype(np.int32))
            cv2.fillConvexPoly(mask, hull, 1, lineType=cv2.LINE_8, shift=4)
        area = int(np.count_nonzero(mask))
        cx0, cy0, cx1, cy1 = max(x0, 0), max(y0, 0), min(x1, width), min(y1, height)
        if cx1 <= cx0 or cy1 <= cy0:
            return 0, area, np.zeros(4, np.int32)
        inside = mask[cy0 - y0:cy1 - y0, cx0 - x0:cx1 - x0].view(bool)
        roi = labels[cy0:cy1, cx0:cx1]
        hidden = int(np.count_nonzero(nearer[roi] & inside)) + area - int(np.count_nonzero(inside))
        own = (roi == label).view(np.uint8)
        visible = cv2.countNonZero(own)
        if visible == 0:
            return 0, hidden, np.zeros(4, np.int32)
        x, y, w, h = cv2.boundingRect(own)  # the extent of the piece's own pixels
        return visible, hidden, np.array([x + cx0, y + cy0, w, h], np.int32)


def exact_unoccluded_px(renderer, scene, placements: list[Placement], geom_labels: np.ndarray,
                        camera: str) -> np.ndarray:
    """Return, per square, the pixels each piece covers when rendered alone (slow: tests only).

    Every other piece, the robot and the distractors are hidden (geom group 5) for one
    segmentation render per piece; pixels outside the image are not counted.

    Args:
        renderer: A :class:`twin.datagen.frames.FrameRenderer` of the scene's model.
        scene: The pool scene.
        placements: The pieces on the board.
        geom_labels: The per-geom labels used for the image.
        camera: The camera name.
    """
    model = scene.model
    groups = model.geom_group.copy()
    out = np.zeros(64, np.int64)
    try:
        for place in placements:
            keep = model.geom(f"{piece_body_name(place.name)}_visual").id
            hide = (geom_labels > 0) & (np.arange(model.ngeom) != keep)
            model.geom_group[:] = np.where(hide, 5, groups)
            renderer.update(scene.data, camera)
            out[place.square] = int(np.count_nonzero(renderer.labels(geom_labels) == place.square + 1))
    finally:
        model.geom_group[:] = groups
    return out

