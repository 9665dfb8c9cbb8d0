"""A helper of the mesh tests (tests/assets): horizontal sections of a piece mesh."""

import numpy as np
import trimesh
from shapely.geometry import MultiLineString, Polygon
from shapely.ops import polygonize


def section(mesh: trimesh.Trimesh, z: float) -> tuple[np.ndarray, list[Polygon]]:
    """Cut the mesh at height z: the segment end points (n, 2) and the closed polygons."""
    segments = trimesh.intersections.mesh_plane(
        mesh, plane_normal=(0, 0, 1), plane_origin=(0, 0, z)
    )
    assert len(segments), f"no section at z={z}"
    xy = segments[:, :, :2]
    polygons = list(polygonize(MultiLineString([tuple(map(tuple, s)) for s in np.round(xy, 12)])))
    return xy.reshape(-1, 2), polygons
