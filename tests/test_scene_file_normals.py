"""The normals the loader gives a mesh, and `fit`: vertex normals are the normalized area-weighted sum of the
face normals around a position (seams welded, -0 the same position, 0 where the faces cancel or none uses the
vertex), finite at extreme coordinates; face normals unweld the mesh; file normals are normalized; fit centres
and scales the bounding box of the vertices faces use; make_mesh refuses bad arrays."""
from __future__ import annotations

import math

import numpy as np
import pytest
import trimesh

from clshade.errors import SceneError
from clshade.meshes import face_normals, make_mesh, welded_vertex_normals
from tests.scene_tables import TETRA_FACES, TETRA_VERTICES, build, mutated


def cube(split: bool) -> trimesh.Trimesh:
    """A cube with 8 shared vertices, or the same triangles each with its own 3 vertices (as STL stores them,
    or as a file that splits vertices along UV seams does)."""
    box = trimesh.creation.box(extents=[2, 2, 2])
    if not split:
        return box
    positions = box.vertices[box.faces].reshape(-1, 3)
    return trimesh.Trimesh(positions, np.arange(len(positions)).reshape(-1, 3), process=False)


def test_split_cube_gets_the_same_smooth_normals_as_a_welded_one():
    welded, split = cube(split=False), cube(split=True)
    smooth = make_mesh("welded", welded.vertices, welded.faces)
    seamed = make_mesh("split", split.vertices, split.faces)
    by_position = {tuple(p): n for p, n in zip(smooth.positions, smooth.vertex_normals)}
    for position, normal in zip(seamed.positions, seamed.vertex_normals):
        np.testing.assert_allclose(normal, by_position[tuple(position)], atol=1e-12)
        assert np.count_nonzero(normal) == 3   # smooth: not an axis-aligned face normal


def test_vertex_normals_are_the_normalized_area_weighted_sum():
    positions = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 1], [9, 9, 9]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 3, 1]])   # areas 2 (normal +z) and 1 (normal +y)
    normals = welded_vertex_normals(positions, faces)
    np.testing.assert_allclose(normals[0], np.array([0, 2, 4]) / math.sqrt(20))
    np.testing.assert_array_equal(normals[4], [0, 0, 0])   # used by no face


def test_negative_zero_is_the_same_position():
    positions = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-0.0, 0, 0], [0, 0, 1], [1, 0, 0]])
    faces = np.array([[0, 1, 2], [3, 4, 5]])
    normals = welded_vertex_normals(positions, faces)
    np.testing.assert_array_equal(normals[0], normals[3])


def test_cancelling_and_degenerate_faces_give_zero_normals():
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 2, 2]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 2, 1], [3, 3, 3]])   # a triangle and its reverse; a point
    mesh = make_mesh("m", positions, faces)
    np.testing.assert_array_equal(mesh.vertex_normals, np.zeros((4, 3)))
    np.testing.assert_array_equal(mesh.face_normals, [[0, 0, 1], [0, 0, -1], [0, 0, 0]])


def test_normals_are_finite_for_extreme_coordinates():
    for scale in (1e-300, 1e300):
        positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]]) * scale
        mesh = make_mesh("m", positions - positions[1], [[0, 1, 2]])
        np.testing.assert_allclose(mesh.face_normals, [[0, 0, 1]])
        np.testing.assert_allclose(mesh.vertex_normals, [[0, 0, 1]] * 3)
    np.testing.assert_array_equal(face_normals(np.array([[0, 0, 0], [3.0, 0, 0], [0, 4.0, 0]]),
                                               np.array([[0, 1, 2]])), [[0, 0, 1]])


def test_face_normals_unweld_the_mesh():
    mesh = build(mutated((("mesh", 0, "normals"), "face"))).meshes[0]
    assert mesh.positions.shape == (12, 3)
    np.testing.assert_array_equal(mesh.faces, np.arange(12).reshape(4, 3))
    np.testing.assert_array_equal(mesh.positions, np.array(TETRA_VERTICES, dtype=float)[TETRA_FACES].reshape(-1, 3))
    np.testing.assert_array_equal(mesh.vertex_normals, np.repeat(mesh.face_normals, 3, axis=0))
    np.testing.assert_allclose(mesh.face_normals[0], [0, 0, -1])


def test_inline_file_normals_are_normalized():
    normals = [[0, 0, 5], [0, 3, 4], [0, 0, 0], [1, 0, 0]]
    mesh = build(mutated((("mesh", 0, "normals"), "file"), (("mesh", 0, "vertex_normals"), normals))).meshes[0]
    np.testing.assert_allclose(mesh.vertex_normals, [[0, 0, 1], [0, 0.6, 0.8], [0, 0, 0], [1, 0, 0]])


def test_fit_uses_the_bounding_box_of_used_vertices():
    vertices = [[1, 1, 1], [5, 1, 1], [1, 2, 1], [1, 1, 3], [100, 100, 100]]   # the last is unused
    mesh = build(mutated((("mesh", 0), {"vertices": vertices, "faces": TETRA_FACES, "fit": True}))).meshes[0]
    used = mesh.positions[:4]
    np.testing.assert_allclose(used.min(axis=0) + used.max(axis=0), [0, 0, 0])
    np.testing.assert_allclose(np.ptp(used, axis=0), [2, 0.5, 1])
    np.testing.assert_allclose(mesh.face_normals, make_mesh("raw", vertices, TETRA_FACES).face_normals)


def test_make_mesh_rejects_bad_arrays():
    with pytest.raises(SceneError, match=r"^cube\.faces: face index 4 out of range for 3 vertices"):
        make_mesh("cube", np.eye(3), [[0, 1, 4]])
    with pytest.raises(SceneError, match=r"^cube\.faces: face indices must be integers"):
        make_mesh("cube", np.eye(3), np.array([[0.0, 1, 2]]))
    with pytest.raises(SceneError, match=r"^cube\.vertices: expected an \(N, 3\) array"):
        make_mesh("cube", np.eye(2), [[0, 1, 1]])
    with pytest.raises(SceneError, match=r"^cube\.matrix: bottom row"):
        make_mesh("cube", np.eye(3), [[0, 1, 2]], matrix=np.ones((4, 4)))
