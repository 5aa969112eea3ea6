"""Extremes of the image and the camera (docs/robustness.md, the rows from `image-1x1` to
`mirror-culled-by-screen-winding`): one-pixel and one-row images, fields of view of 1e-3 and 179.9 degrees, and
model matrices that scale unevenly or mirror, each for every method x model x build against the reference
(tests/extremes.py) and the case's own documented result.
"""
from __future__ import annotations

from functools import partial as P

import numpy as np

from clshade.procedural import uv_sphere
from clshade.scene import Light, Scene
from tests.extremes import (AMBIENT, BACKGROUND, Case, Frame, extreme_case_test, extreme_coverage_test, facing,
                            fan_square, for_methods, mesh, quad_scene, same_image_as, sphere)
from tests.scenes import QUAD, scene_of


# -- image and camera

def one_pixel() -> Scene:
    return quad_scene([fan_square()], width=1, height=1)


def one_row() -> Scene:
    # fov_y 60 and an aspect of 48: a strip 60 wide at distance 3 spans 17 of the 48 pixels
    positions, faces = QUAD
    return quad_scene([mesh(positions * [30.0, 1.0, 1.0], faces)], width=48, height=1)


def narrow_fov() -> Scene:
    # a sphere of radius 1e-5 at distance 3 fills a third of a 1e-3 degree field of view
    return quad_scene([sphere(1e-5)], fov_y=1e-3, near=2.5, far=3.5)


def wide_fov() -> Scene:
    # inside a cube (faces inward) with a light at the eye and fov 179.9: nearly every pixel sees a side wall
    # at a ray 89.9 degrees off the view axis. 33 x 32 pixels: no pixel centre on the cube's edges' images.
    corners = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    quads = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    faces = np.array([tri for a, b, c, d in quads for tri in ([a, b, c], [a, c, d])])
    centroids = corners[faces].mean(axis=1)
    faces = np.array([facing(corners, f[None], -c)[0] for f, c in zip(faces, centroids)])
    headlamp = Light("point", position=(0.0, 0.0, 0.0), diffuse=(0.9, 0.9, 0.9), specular=(0.5, 0.5, 0.5))
    return scene_of([mesh(corners, faces, normals="face")], (AMBIENT, headlamp), width=33, height=32,
                    eye=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0), fov_y=179.9, near=1e-4, far=10.0,
                    background=BACKGROUND)


STRETCH = np.diag([1.6, 0.6, 1.0, 1.0])
STRETCH[:3, 3] = [0.1, 0.2, 0.0]
MIRROR = np.diag([-1.2, 0.8, 1.0, 1.0])


def stretched(pre_transformed: bool = False) -> Scene:
    positions, faces = uv_sphere(12, 24)
    if pre_transformed:   # the same ellipsoid given in its own coordinates
        return quad_scene([mesh(positions @ STRETCH[:3, :3].T + STRETCH[:3, 3], faces)])
    return quad_scene([mesh(positions, faces, matrix=STRETCH)])


def mirrored() -> Scene:
    # the mirror reverses every triangle's winding on screen: with cull = "back" the near half (now clockwise)
    # is culled and the far half is seen from inside
    return quad_scene([sphere(matrix=MIRROR)], cull="back")


# -----------------------------------------------------------------------------------------------------------
# The camera cases' own checks


def drawn_triangles_face_away(frame: Frame) -> None:
    """Culling by on-screen winding: after a mirror, the triangles drawn are the world-space back faces."""
    (only,) = frame.scene.meshes
    linear = only.matrix[:3, :3]
    normals = only.face_normals @ np.linalg.inv(linear)            # rows: (M^-T n)^T
    centroids = only.positions[only.faces].mean(axis=1) @ linear.T + only.matrix[:3, 3]
    drawn = np.unique(frame.ids[frame.covered])
    toward_eye = np.asarray(frame.scene.camera.eye) - centroids[drawn]
    assert len(drawn) > 0 and np.all(np.einsum("ij,ij->i", normals[drawn], toward_eye) < 0), frame.where()


# -----------------------------------------------------------------------------------------------------------
# The catalogue

CASES = [
    # image and camera
    Case("image-1x1", one_pixel),
    Case("image-48x1", one_row),
    Case("fov-1e-3", narrow_fov),
    Case("fov-179.9", wide_fov, coverage=()),
    Case("non-uniform-scale", stretched, (for_methods(["flat"], same_image_as(P(stretched, True), atol=1e-4)),)),
    Case("mirror-culled-by-screen-winding", mirrored, (drawn_triangles_face_away,), coverage=()),
]


test_extreme_case = extreme_case_test(CASES)
test_extreme_coverage = extreme_coverage_test(CASES)
