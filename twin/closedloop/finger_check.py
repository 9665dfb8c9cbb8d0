"""The hand-eye check: the robot's own gripper in the hand camera's depth image.

The hand camera sees part of the hand and the right finger at the edge of every image (the hover
view keeps the board clear of them). Camera and gripper are bolted together, so where the
gripper appears in the camera does not depend on where the arm is, only on the hand-eye
transform: back-projected through the camera pose the robot *believes*, the gripper's points
land where the robot's model of its gripper (its CAD, posed by the arm's forward kinematics)
puts them, moved by the calibration's translation error. The check measures that offset, and
so the calibration error, from the image alone (no truth):

1. :class:`GripperModel` samples the visible surfaces of the hand's and the fingers' geoms in
   their bodies' frames (the robot's CAD: the printed fingers' boxes and the hand's mesh), with
   their outward normals, once per scene;
2. :func:`check_hand_eye` takes a depth image's points nearer than :data:`NEAR_DEPTH` (nothing
   but the gripper comes that close to the camera, from the approach height up), back-projected
   through the believed camera (:mod:`twin.closedloop.depth_view`), poses the model where the
   robot believes its gripper is, keeps the model points that face the camera, and fits the
   translation between the two clouds by trimmed point-to-point ICP (translation only: the
   calibration's rotation error, 0.1 deg, moves the gripper's points by 0.1-0.2 mm at 5-12 cm).
   :func:`measure` does both for one :class:`~twin.closedloop.depth_view.DepthView` and returns
   the error in the camera's optical frame too, which :func:`recalibrated` turns into the
   correction of a localized board.

What the check cannot see: the rotation error (it moves the board's points at 0.6 m by about
1 mm, the gripper's by 0.2 mm) and the arm's own positioning error (camera and fingers move
together). A real printed finger deviates from its CAD by a print tolerance the twin does not
model; the depth noise (:data:`twin.config.DEPTH_NOISE_RELATIVE`) and the pixel grid are what
limit it here.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import mujoco
import numpy as np
import trimesh
from scipy.spatial import cKDTree

from twin.closedloop.depth_view import DepthView
from twin.core.transforms import quat_matrix
from twin.perception.projection import camera_to_world
from twin.robot.world_model import WorldModel
from twin.scenes.builder import PANDA_PREFIX, TwinScene

#: The bodies whose geoms the camera sees at the image's edge.
GRIPPER_BODIES = ("hand", "left_finger", "right_finger")
#: m: camera depth under which a point belongs to the gripper (pieces stay below it at the
#: approach height: the king's top is 0.14 m from the camera there, the finger's tip 0.118 m).
NEAR_DEPTH = 0.13
#: m: spacing of the model's surface samples.
MODEL_SPACING = 0.0007
#: m: the trimming thresholds of the ICP's passes, coarse to fine (last one repeated).
TRIM = (0.03, 0.02, 0.012, 0.008, 0.005, 0.003, 0.002)
#: ICP passes at the finest threshold, at most (it stops once the step is below STEP_DONE).
FINE_PASSES = 40
STEP_DONE = 2e-6
#: Fewest inlier points, and the largest RMS residual (m), that make a check.
MIN_POINTS = 300
MAX_RMS = 0.0012
#: Every n-th pixel along each image axis enters the fit.
PIXEL_STRIDE = 3


@dataclass(frozen=True)
class HandEyeCheck:
    """What one check found.

    Attributes:
        found: Whether the fit converged on enough of the gripper.
        offset: World (3,) offset of the gripper's back-projected points from the model (m): the
            calibration error as the believed camera shows it (zero if not found).
        points: Inlier points of the final pass.
        rms: Their RMS residual (m).
    """

    found: bool
    offset: np.ndarray
    points: int
    rms: float

    def to_dict(self) -> dict:
        return {"found": self.found, "offset_mm": [round(float(v) * 1e3, 3) for v in self.offset],
                "points": self.points, "rms_mm": round(self.rms * 1e3, 3)}


#: Surface samples by mesh content, count and seed: every scene of a process has the same
#: gripper, sampled once (trimesh's even sampling of the hand and fingers takes some 1.5 s, which
#: the grasp benchmark paid for each of its 72 conditions).
_SAMPLES: dict[tuple[str, int, int], tuple[np.ndarray, np.ndarray]] = {}


def _even_samples(mesh: trimesh.Trimesh, count: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Return ``trimesh.sample.sample_surface_even(mesh, count, seed=seed)``, remembered."""
    digest = hashlib.sha1(np.ascontiguousarray(mesh.vertices).tobytes()
                          + np.ascontiguousarray(mesh.faces).tobytes()).hexdigest()
    key = (digest, count, seed)
    if key not in _SAMPLES:
        points, faces = trimesh.sample.sample_surface_even(mesh, count, seed=seed)
        points.setflags(write=False)
        faces.setflags(write=False)
        _SAMPLES[key] = (points, faces)
    return _SAMPLES[key]


@dataclass(frozen=True)
class _Surface:
    body: int
    points: np.ndarray  # (N, 3) in the body frame
    normals: np.ndarray  # (N, 3) in the body frame


class GripperModel:
    """Surface samples of the gripper's visible geoms in their bodies' frames (the robot's CAD)."""

    def __init__(self, scene: TwinScene, spacing: float = MODEL_SPACING) -> None:
        model = scene.model
        self._surfaces: list[_Surface] = []
        for name in GRIPPER_BODIES:
            body = model.body(PANDA_PREFIX + name).id
            for g in np.nonzero(model.geom_bodyid == body)[0]:
                if model.geom_group[g] > 2 or model.geom_rgba[g, 3] == 0:
                    continue  # collision-only geoms are not drawn
                mesh = _geom_mesh(model, int(g))
                if mesh is None:
                    continue
                count = max(int(mesh.area / spacing ** 2), 50)
                # seeded by the geom's place among the gripper's, not its index in the scene
                # (the pieces come first): the robot's CAD is the same whatever stands on the board
                points, faces = _even_samples(mesh, count, len(self._surfaces))
                R = quat_matrix(model.geom_quat[g])
                pos = model.geom_pos[g]
                self._surfaces.append(_Surface(
                    body, points @ R.T + pos, mesh.face_normals[faces] @ R.T))

    def visible_points(self, data: mujoco.MjData, camera_xyz: np.ndarray,
                       arm_offset: np.ndarray) -> np.ndarray:
        """Return the world points of the surfaces facing the camera, where the robot believes.

        Args:
            data: The arm's state (its joint angles: the forward kinematics).
            camera_xyz: The believed camera position (world).
            arm_offset: How far the real arm stands from where the robot believes it (world,
                m): the robot's model of itself is the kinematics' pose less this.
        """
        out = []
        for s in self._surfaces:
            R = data.xmat[s.body].reshape(3, 3)
            p = s.points @ R.T + data.xpos[s.body] - arm_offset
            n = s.normals @ R.T
            out.append(p[np.einsum("ij,ij->i", n, camera_xyz - p) > 0])
        return np.concatenate(out) if out else np.zeros((0, 3))


def check_hand_eye(observed: np.ndarray, model_points: np.ndarray) -> HandEyeCheck:
    """Fit the translation that carries the model's points onto the observed gripper points.

    Args:
        observed: (N, 3) world points back-projected through the believed camera (the gripper's
            pixels only: see :data:`NEAR_DEPTH`).
        model_points: (M, 3) the model's visible world points (:meth:`GripperModel.visible_points`).
    """
    observed = np.asarray(observed, dtype=float)
    model_points = np.asarray(model_points, dtype=float)
    none = HandEyeCheck(False, np.zeros(3), 0, float("inf"))
    if len(observed) < MIN_POINTS or len(model_points) == 0:
        return none
    tree = cKDTree(model_points)
    t = np.zeros(3)
    passes = list(TRIM) + [TRIM[-1]] * FINE_PASSES
    inliers, rms = np.zeros(len(observed), bool), float("inf")
    for i, threshold in enumerate(passes):
        dist, idx = tree.query(observed - t)
        inliers = dist < threshold
        if inliers.sum() < MIN_POINTS:
            return none
        step = (observed[inliers] - model_points[idx[inliers]]).mean(axis=0) - t
        t = t + step
        rms = float(np.sqrt(np.mean(dist[inliers] ** 2)))
        if i >= len(TRIM) and np.linalg.norm(step) < STEP_DONE:
            break
    found = rms <= MAX_RMS
    return HandEyeCheck(found, t if found else np.zeros(3), int(inliers.sum()), rms)


def measure(view: DepthView, data: mujoco.MjData, gripper: GripperModel,
            arm_offset: np.ndarray) -> tuple[HandEyeCheck, tuple[float, float, float] | None]:
    """Check the calibration on the gripper in one depth image.

    Args:
        view: The depth image as the robot sees it.
        data: The arm's state (the model's pose, by forward kinematics).
        gripper: The robot's model of its gripper.
        arm_offset: How far the real arm stands from where the robot believes it (m).

    Returns:
        The check and, when it found the gripper, the calibration's translation error in the
        camera's optical frame (m); else None.
    """
    points = view.camera_points[::PIXEL_STRIDE, ::PIXEL_STRIDE]
    T = view.T_world_camera
    near = camera_to_world(points[points[..., 2] < NEAR_DEPTH], T)
    check = check_hand_eye(near, gripper.visible_points(data, T[:3, 3], arm_offset))
    if not check.found:
        return check, None
    return check, tuple(float(v) for v in T[:3, :3].T @ check.offset)


def recalibrated(world: WorldModel, calibration_optical, R_hover_camera: np.ndarray) -> WorldModel:
    """Return the belief with its board corrected by a measured calibration error.

    The error (the camera's optical frame) is turned into the world by the hover view's believed
    camera rotation, as it moved the localized board; the belief then adds no compensation
    (:meth:`twin.robot.world_model.WorldModel.recalibrated`). Without a measurement (None) the
    belief is returned as it is.
    """
    if calibration_optical is None:
        return world
    shift = np.asarray(R_hover_camera, dtype=float) @ np.asarray(calibration_optical)
    return world.recalibrated(shift[:2])


def _geom_mesh(model: mujoco.MjModel, g: int) -> trimesh.Trimesh | None:
    """Return a geom's surface in the geom's frame (boxes and meshes; other shapes: None)."""
    kind = model.geom_type[g]
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        return trimesh.creation.box(extents=2 * model.geom_size[g])
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        m = model.geom_dataid[g]
        v0, nv = model.mesh_vertadr[m], model.mesh_vertnum[m]
        f0, nf = model.mesh_faceadr[m], model.mesh_facenum[m]
        return trimesh.Trimesh(model.mesh_vert[v0:v0 + nv].copy(),
                               model.mesh_face[f0:f0 + nf].copy(), process=False)
    return None
