"""Tests of twin.scenes.usd_geometry: the surfaces of primitives, as USD takes them."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from twin.scenes.usd_geometry import box, planar_uv, plane, round_shape

G = mujoco.mjtGeom


def _face_normals(surface) -> np.ndarray:
    """Each face's normal from its winding (counter-clockwise seen from outside: USD's
    right-handed orientation)."""
    normals, start = [], 0
    for count in surface.counts:
        corners = surface.points[surface.indices[start:start + count]]
        normals.append(np.cross(corners[1] - corners[0], corners[2] - corners[1]))
        start += count
    return np.array([n / np.linalg.norm(n) for n in normals])


def test_a_box_has_flat_outward_faces() -> None:
    half = np.array([0.24, 0.24, 0.0075])
    surface = box(half, None)
    assert len(surface.points) == 24 and list(surface.counts) == [4] * 6
    np.testing.assert_allclose(_face_normals(surface), surface.normals, atol=1e-12)
    centres = [surface.points[4 * k:4 * k + 4].mean(axis=0) for k in range(6)]
    for centre, normal in zip(centres, surface.normals):
        assert centre @ normal == pytest.approx(np.abs(normal) @ half)  # each face on its side
    np.testing.assert_allclose(np.abs(surface.points).max(axis=0), half)


def test_the_texture_spans_the_whole_top_face_once() -> None:
    half = np.array([0.24, 0.24, 0.0075])
    scale = (1 / 0.48, 1 / 0.48)  # texrepeat 1 across the board
    surface = box(half, scale)
    top = surface.points[:, 2] > 0
    uv = {tuple(p[:2]): tuple(t) for p, t in zip(surface.points[top], surface.uv[top])}
    assert uv[(-0.24, 0.24)] == pytest.approx((0, 1))  # the a8 corner: the image's top left
    assert uv[(0.24, -0.24)] == pytest.approx((1, 0))  # h1: bottom right
    np.testing.assert_allclose(planar_uv(np.zeros((1, 3)), scale), [[0.5, 0.5]])
    assert _face_normals(plane(np.array([4.0, 4.0]), None))[0] == pytest.approx([0, 0, 1])


@pytest.mark.parametrize("kind, size, extent", [
    (G.mjGEOM_SPHERE, [0.1, 0, 0], [0.1, 0.1, 0.1]),
    (G.mjGEOM_CYLINDER, [0.1, 0.3, 0], [0.1, 0.1, 0.3]),
    (G.mjGEOM_CAPSULE, [0.1, 0.3, 0], [0.1, 0.1, 0.4]),
    (G.mjGEOM_ELLIPSOID, [0.1, 0.2, 0.3], [0.1, 0.2, 0.3]),
])
def test_round_shapes_are_centred_and_sized_as_mujoco_sizes_them(kind, size, extent) -> None:
    surface = round_shape(int(kind), np.array(size, dtype=float), None)
    np.testing.assert_allclose(surface.points.max(axis=0), extent, atol=1e-9)
    np.testing.assert_allclose(surface.points.min(axis=0), -np.array(extent), atol=1e-9)
    assert surface.double_sided and surface.counts.sum() == len(surface.indices)
