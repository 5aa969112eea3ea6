"""Mesh files a scene names: their errors (missing, a directory, empty, corrupt, of no mesh type, bad face
indices), each format loaded unaltered, glTF's nodes joined in file order with their transforms (a mirror
keeping the front face), OBJ sections in file order, file normals, and a warning for appearance clshade does
not use."""
from __future__ import annotations

import warnings

import numpy as np
import pytest
import trimesh

from clshade.errors import SceneError
from clshade.scenefile import load_scene
from tests.scene_tables import write_scene


@pytest.mark.parametrize("setup, message", [
    (lambda d: None, "scene.toml: mesh[0].path: m.obj: no such file"),
    (lambda d: (d / "m.obj").mkdir(), "scene.toml: mesh[0].path: m.obj: is a directory"),
    (lambda d: (d / "m.obj").write_text(""), "scene.toml: mesh[0].path: m.obj: has no triangles"),
    (lambda d: (d / "m.obj").write_text("v 0 0 0\nv 1 0 0\n"), "scene.toml: mesh[0].path: m.obj: has no triangles"),
    (lambda d: (d / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"),
     "scene.toml: mesh[0].path: m.obj: not a mesh trimesh can read"),
    (lambda d: (d / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n"),
     "scene.toml: mesh[0].path: m.obj: vertex coordinates must be finite"),
])
def test_mesh_file_error(tmp_path, setup, message):
    setup(tmp_path)
    with pytest.raises(SceneError) as error:
        load_scene(write_scene(tmp_path, "m.obj"))
    assert str(error.value).startswith(message)


def test_corrupt_mesh_file(tmp_path):
    (tmp_path / "corrupt.glb").write_bytes(b"\x00\x01 not a glb " * 8)
    with pytest.raises(SceneError, match=r"^scene\.toml: mesh\[0\]\.path: corrupt\.glb: not a mesh trimesh can read"):
        load_scene(write_scene(tmp_path, "corrupt.glb"))


def test_unsupported_mesh_file_type(tmp_path):
    (tmp_path / "m.blend").write_bytes(b"BLENDER")
    with pytest.raises(SceneError, match=r"^scene\.toml: mesh\[0\]\.path: m\.blend: not a mesh file type"):
        load_scene(write_scene(tmp_path, "m.blend"))


PLY_TRIANGLES = """ply
format ascii 1.0
element vertex 3
property float x
property float y
property float z
element face 2
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
3 0 1 2
3 0 1 {last}
"""


@pytest.mark.parametrize("last, message", [(5, "face index 5 out of range for 3 vertices"),
                                           (-1, "face index -1 is negative")])
def test_bad_face_index_in_a_file_the_loader_accepts(tmp_path, last, message):
    (tmp_path / "m.ply").write_text(PLY_TRIANGLES.format(last=last))
    with pytest.raises(SceneError) as error:
        load_scene(write_scene(tmp_path, "m.ply"))
    assert str(error.value) == f"scene.toml: mesh[0].path: m.ply: {message}"


@pytest.mark.parametrize("file_type", ["obj", "ply", "off", "stl", "glb"])
def test_mesh_file_formats_load_unaltered(tmp_path, file_type):
    # A duplicated vertex, an unused vertex and a degenerate face: a processing loader would change all three.
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 0, 1], [5, 5, 5]], dtype=float)
    faces = np.array([[0, 1, 2], [0, 3, 4], [0, 1, 1]])
    trimesh.Trimesh(positions, faces, process=False).export(tmp_path / f"m.{file_type}")
    mesh = load_scene(write_scene(tmp_path, f"m.{file_type}")).meshes[0]
    assert len(mesh.faces) == 3
    np.testing.assert_allclose(mesh.positions[mesh.faces], positions[faces], atol=1e-6)
    if file_type != "stl":   # STL stores no indexed vertices, so the unused one is gone
        assert len(mesh.positions) == len(positions)


def test_glb_geometries_joined_in_file_order_with_node_transforms(tmp_path):
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.creation.box(extents=[1, 1, 1]), node_name="small", geom_name="small")
    scene.add_geometry(trimesh.creation.box(extents=[2, 2, 2]), node_name="big", geom_name="big",
                       transform=trimesh.transformations.translation_matrix([0, 10, 0]))
    scene.export(tmp_path / "two.glb")
    mesh = load_scene(write_scene(tmp_path, "two.glb")).meshes[0]
    assert mesh.positions.shape == (16, 3) and mesh.faces.shape == (24, 3)
    small, big = mesh.positions[:8], mesh.positions[8:]
    np.testing.assert_allclose(np.ptp(small, axis=0), [1, 1, 1])
    np.testing.assert_allclose(np.ptp(big, axis=0), [2, 2, 2])
    np.testing.assert_allclose(big.mean(axis=0), [0, 10, 0])
    assert mesh.faces[:12].max() < 8 <= mesh.faces[12:].min()


def test_mirroring_node_transform_keeps_the_front_face(tmp_path):
    triangle = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)   # front: +z
    scene = trimesh.Scene()
    scene.add_geometry(triangle, transform=np.diag([-1.0, 1.0, 1.0, 1.0]))
    scene.export(tmp_path / "mirror.glb")
    mesh = load_scene(write_scene(tmp_path, "mirror.glb")).meshes[0]
    np.testing.assert_allclose(mesh.face_normals, [[0, 0, 1]])
    assert mesh.positions[:, 0].max() == 0.0   # mirrored


def test_obj_sections_keep_file_order(tmp_path):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                    "usemtl red\nf 1 2 3\nusemtl blue\nf 1 2 4\nusemtl red\nf 1 3 4\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # materials named but not loadable: nothing to warn about
        mesh = load_scene(write_scene(tmp_path, "m.obj")).meshes[0]
    corners = mesh.positions[mesh.faces]
    np.testing.assert_array_equal(corners.sum(axis=1), [[1, 1, 0], [1, 0, 1], [0, 1, 1]])


def test_file_normals_from_an_obj_with_vn_lines(tmp_path):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nvn 0 3 4\nvn 0 0 0\n"
                                    "f 1//1 2//2 3//3\n")
    mesh = load_scene(write_scene(tmp_path, "m.obj", 'normals = "file"\n')).meshes[0]
    np.testing.assert_allclose(mesh.vertex_normals, [[0, 0, 1], [0, 0.6, 0.8], [0, 0, 0]])


def test_file_normals_missing(tmp_path):
    (tmp_path / "m.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(SceneError, match=r'^scene\.toml: mesh\[0\]\.path: m\.obj: has no vertex normals, '
                                         r'which normals = "file" needs'):
        load_scene(write_scene(tmp_path, "m.obj", 'normals = "file"\n'))


def test_file_normals_from_ply_and_their_node_transform_in_glb(tmp_path):
    box = trimesh.creation.box(extents=[2, 2, 2])
    box.vertex_normals   # computed, so the exporters write them
    box.export(tmp_path / "box.ply")
    mesh = load_scene(write_scene(tmp_path, "box.ply", 'normals = "file"\n')).meshes[0]
    np.testing.assert_allclose(mesh.vertex_normals, box.vertex_normals, atol=1e-6)

    scene = trimesh.Scene()
    scene.add_geometry(box, transform=np.diag([1.0, 4.0, 1.0, 1.0]))   # stretch y: normals tilt toward xz
    scene.export(tmp_path / "box.glb")
    mesh = load_scene(write_scene(tmp_path, "box.glb", 'normals = "file"\n')).meshes[0]
    expected = box.vertex_normals * [1, 0.25, 1]
    np.testing.assert_allclose(mesh.vertex_normals, expected / np.linalg.norm(expected, axis=1)[:, None],
                               atol=1e-6)


def test_unused_appearance_warns_once_per_mesh(tmp_path):
    coloured = trimesh.creation.box()
    coloured.visual.vertex_colors = [255, 0, 0, 255]
    coloured.export(tmp_path / "coloured.ply")
    other = trimesh.creation.box()
    other.visual.face_colors = [0, 255, 0, 255]
    scene = trimesh.Scene([coloured, other])   # two coloured geometries, one [[mesh]]
    scene.export(tmp_path / "two.glb")
    (tmp_path / "uv.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    for name, what in [("coloured.ply", "colours"), ("two.glb", ""), ("uv.obj", "textures or materials")]:
        with pytest.warns(UserWarning) as record:
            load_scene(write_scene(tmp_path, name))
        assert len(record) == 1, [str(w.message) for w in record]
        assert str(record[0].message).startswith(f"scene.toml: mesh[0].path: {name}: has ")
        assert what in str(record[0].message)


def test_plain_mesh_file_does_not_warn(tmp_path):
    trimesh.creation.box().export(tmp_path / "box.glb")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_scene(write_scene(tmp_path, "box.glb"))
