"""The scene loader: defaults, every documented error, mesh files, normals, and a fuzz test (only SceneError)."""
from __future__ import annotations

import copy
import json
import math
import re
import tempfile
import warnings
from pathlib import Path
from typing import Any, Iterable

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clshade.errors import SceneError
from clshade.meshes import face_normals, make_mesh, welded_vertex_normals
from clshade.scene import Camera, Light, Material, Shading
from clshade.scenefile import (load_scene, parse_size, scene_from_table, validate_camera, validate_lights,
                               validate_shading, validate_size)

TETRA_VERTICES = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
TETRA_FACES = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]   # counter-clockwise seen from outside

BASE: dict[str, Any] = {
    "output": {"width": 64, "height": 48},
    "camera": {"eye": [0, 0.5, 3], "target": [0, 0, 0]},
    "mesh": [{"vertices": TETRA_VERTICES, "faces": TETRA_FACES}],
    "light": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
              {"type": "point", "position": [2, 3, 4]},
              {"type": "directional", "direction": [-1, 1, 0.5]}],
}
DELETE = object()

MINIMAL_TOML = """
[output]
width = 64
height = 48

[camera]
eye = [0, 0.5, 3]
target = [0, 0, 0]

[[mesh]]
path = "{path}"
"""


def mutated(*changes: tuple[tuple, Any]) -> dict:
    """A deep copy of BASE with each (key path, value) set, or deleted where value is DELETE."""
    table = copy.deepcopy(BASE)
    for path, value in changes:
        parent = table
        for key in path[:-1]:
            parent = parent[key]
        if value is DELETE:
            del parent[path[-1]]
        else:
            parent[path[-1]] = value
    return table


def build(table: dict, directory: Path = Path(".")):
    return scene_from_table(table, directory / "scene.toml")


def write_scene(directory: Path, mesh_path: str, extra: str = "") -> Path:
    path = directory / "scene.toml"
    path.write_text(MINIMAL_TOML.format(path=mesh_path) + extra)
    return path


def cube(split: bool) -> trimesh.Trimesh:
    """A cube with 8 shared vertices, or the same triangles each with its own 3 vertices (as STL stores them,
    or as a file that splits vertices along UV seams does)."""
    box = trimesh.creation.box(extents=[2, 2, 2])
    if not split:
        return box
    positions = box.vertices[box.faces].reshape(-1, 3)
    return trimesh.Trimesh(positions, np.arange(len(positions)).reshape(-1, 3), process=False)


# ---------------------------------------------------------------------------------------------------------------
# Defaults and values


def test_defaults():
    scene = build({"output": {"width": 64, "height": 48}, "camera": {"eye": [0, 0, 3], "target": [0, 0, 0]},
                   "mesh": [{"vertices": TETRA_VERTICES, "faces": TETRA_FACES}]})
    assert scene.output.background == (0.0, 0.0, 0.0)
    assert scene.camera == Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0))
    assert scene.shading == Shading()
    assert scene.lights == ()
    mesh = scene.meshes[0]
    assert mesh.material == Material(ka=(0.1,) * 3, kd=(0.8,) * 3, ks=(0.5,) * 3, shininess=32.0,
                                     blinn_shininess=128.0)
    np.testing.assert_array_equal(mesh.matrix, np.eye(4))
    assert scene.name == "scene.toml"


def test_light_defaults_and_integers_as_numbers():
    ambient, point, directional = build(BASE).lights
    assert ambient.color == (0.1, 0.1, 0.1)
    assert point.position == (2.0, 3.0, 4.0) and all(isinstance(x, float) for x in point.position)
    assert point.color == point.diffuse == point.specular == (1.0, 1.0, 1.0)
    assert point.attenuation == (1.0, 0.0, 0.0)
    assert directional.direction == (-1.0, 1.0, 0.5)


def test_light_diffuse_and_specular_default_to_color():
    light = build(mutated((("light", 1), {"type": "point", "position": [0, 0, 1], "color": [0.5, 0.4, 0.3],
                                          "specular": [2, 2, 2]}))).lights[1]
    assert light.diffuse == (0.5, 0.4, 0.3) and light.specular == (2.0, 2.0, 2.0)


def test_blinn_shininess_defaults_to_four_times_shininess():
    material = build(mutated((("mesh", 0, "material"), {"shininess": 10}))).meshes[0].material
    assert material.shininess == 10.0 and material.blinn_shininess == 40.0
    material = build(mutated((("mesh", 0, "material"), {"shininess": 10, "blinn_shininess": 7}))).meshes[0].material
    assert material.blinn_shininess == 7.0


def test_every_setting_read():
    table = mutated(
        (("output", "background"), [0, 0.5, 1]),
        (("camera", "up"), [0, 0, 1]), (("camera", "fov_y"), 60), (("camera", "near"), 1), (("camera", "far"), 5),
        (("shading",), {"method": "gouraud", "model": "blinn-phong", "cull": "back", "precision": "float64",
                        "math": "fast", "renormalize": False, "kernels": "generic"}),
        (("mesh", 0, "material"), {"ka": [0, 0, 0], "kd": [2, 1, 0], "ks": [1, 1, 1], "shininess": 0}),
        (("light", 1, "attenuation"), [0, 0, 1]))
    scene = build(table)
    assert scene.output.background == (0.0, 0.5, 1.0)
    assert scene.camera == Camera(eye=(0.0, 0.5, 3.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov_y=60.0,
                                  near=1.0, far=5.0)
    assert scene.shading == Shading("gouraud", "blinn-phong", "back", "float64", "fast", False, "generic")
    assert scene.meshes[0].material == Material((0.0,) * 3, (2.0, 1.0, 0.0), (1.0,) * 3, 0.0, 0.0)
    assert scene.lights[1].attenuation == (0.0, 0.0, 1.0)


def test_matrix_rows_are_row_major_and_a_tiny_uniform_scale_is_accepted():
    rows = [[1e-5, 0, 0, 1], [0, 1e-5, 0, 2], [0, 0, 1e-5, 3], [0, 0, 0, 1]]
    mesh = build(mutated((("mesh", 0, "matrix"), rows))).meshes[0]
    np.testing.assert_array_equal(mesh.matrix, np.array(rows, dtype=float))


def test_load_scene_reads_toml_and_resolves_mesh_paths_against_the_scene_directory(tmp_path, monkeypatch):
    (tmp_path / "meshes").mkdir()
    trimesh.Trimesh(TETRA_VERTICES, TETRA_FACES, process=False).export(tmp_path / "meshes" / "tetra.off")
    scene_dir = tmp_path / "scenes"
    scene_dir.mkdir()
    path = write_scene(scene_dir, "../meshes/tetra.off")
    monkeypatch.chdir(tmp_path / "meshes")   # not the scene's directory: paths must not depend on it
    scene = load_scene(path)
    assert scene.path == path and scene.meshes[0].name == "../meshes/tetra.off"
    np.testing.assert_array_equal(scene.meshes[0].faces, TETRA_FACES)


# ---------------------------------------------------------------------------------------------------------------
# Every documented error, with the key it names

TABLE_ERRORS = [
    ((("surface",), 1), "scene.toml: surface: unknown key"),
    ((("output",), 5), "scene.toml: output: expected a table, got 5"),
    ((("output", "width"), DELETE), "scene.toml: output.width: required key missing"),
    ((("output", "height"), DELETE), "scene.toml: output.height: required key missing"),
    ((("output", "width"), 0), "scene.toml: output.width: must be in 1..16384, got 0"),
    ((("output", "height"), 16385), "scene.toml: output.height: must be in 1..16384, got 16385"),
    ((("output", "width"), 64.0), "scene.toml: output.width: expected an integer, got 64.0"),
    ((("output", "width"), True), "scene.toml: output.width: expected an integer, got true"),
    ((("output",), {"width": 16384, "height": 4097}), "scene.toml: output.width * output.height: must be <= 2^26"),
    ((("output", "background"), [0, 2, 0]), "scene.toml: output.background[1]: must be in [0, 1], got 2"),
    ((("output", "background"), [0, 0]), "scene.toml: output.background: expected 3 numbers, got 2"),
    ((("output", "dpi"), 72), "scene.toml: output.dpi: unknown key"),
    ((("camera",), DELETE), "scene.toml: camera.eye: required key missing"),
    ((("camera", "target"), DELETE), "scene.toml: camera.target: required key missing"),
    ((("camera", "eye"), "front"), 'scene.toml: camera.eye: expected an array of 3 numbers, got "front"'),
    ((("camera", "eye"), [0, math.nan, 3]), "scene.toml: camera.eye[1]: must be finite, got nan"),
    ((("camera", "eye"), [0, 0, math.inf]), "scene.toml: camera.eye[2]: must be finite, got inf"),
    ((("camera", "eye"), [0, True, 3]), "scene.toml: camera.eye[1]: expected a number, got true"),
    ((("camera", "eye"), [10 ** 400, 0, 3]), "scene.toml: camera.eye[0]: out of float64's range"),
    ((("camera", "target"), [0, 0.5, 3]), "scene.toml: camera.target: must differ from camera.eye"),
    ((("camera", "up"), [0, 0, 0]), "scene.toml: camera.up: must not be zero"),
    ((("camera", "up"), [0, -1, -6]), "scene.toml: camera.up: parallel to target - eye"),
    ((("camera", "fov_y"), 180), "scene.toml: camera.fov_y: must be in (0, 180) degrees, got 180"),
    ((("camera", "fov_y"), 0), "scene.toml: camera.fov_y: must be in (0, 180) degrees, got 0"),
    ((("camera", "near"), -1), "scene.toml: camera.near: must be > 0, got -1"),
    ((("camera", "far"), 0.05), "scene.toml: camera.far: must be > camera.near (0.1), got 0.05"),
    ((("camera", "zoom"), 2), "scene.toml: camera.zoom: unknown key"),
    ((("shading",), {"method": "smooth"}),
     'scene.toml: shading.method: expected one of "flat", "gouraud", "phong", got "smooth"'),
    ((("shading",), {"model": "cook-torrance"}), "scene.toml: shading.model: expected one of"),
    ((("shading",), {"cull": "front"}), "scene.toml: shading.cull: expected one of"),
    ((("shading",), {"precision": "float16"}), "scene.toml: shading.precision: expected one of"),
    ((("shading",), {"math": 1}), "scene.toml: shading.math: expected one of"),
    ((("shading",), {"kernels": "fast"}), "scene.toml: shading.kernels: expected one of"),
    ((("shading",), {"renormalize": 1}), "scene.toml: shading.renormalize: expected true or false, got 1"),
    ((("shading",), {"samples": 4}), "scene.toml: shading.samples: unknown key"),
    ((("mesh",), DELETE), "scene.toml: mesh: required key missing"),
    ((("mesh",), []), "scene.toml: mesh: at least one [[mesh]] is required"),
    ((("mesh",), {"path": "a.obj"}), "scene.toml: mesh: expected an array of tables ([[mesh]]), got a table"),
    ((("mesh", 0), 5), "scene.toml: mesh[0]: expected a table, got 5"),
    ((("mesh", 0, "colour"), 5), "scene.toml: mesh[0].colour: unknown key"),
    ((("mesh", 0, "path"), "a.obj"), "scene.toml: mesh[0].vertices: not allowed with mesh[0].path"),
    ((("mesh", 0), {}), "scene.toml: mesh[0].path: required key missing"),
    ((("mesh", 0), {"path": 3}), "scene.toml: mesh[0].path: expected a file name, got 3"),
    ((("mesh", 0, "faces"), DELETE), "scene.toml: mesh[0].faces: required key missing"),
    ((("mesh", 0, "vertices"), DELETE), "scene.toml: mesh[0].vertices: required key missing"),
    ((("mesh", 0, "vertices"), [[0, 0]]), "scene.toml: mesh[0].vertices[0]: expected 3 numbers, got 2"),
    ((("mesh", 0, "vertices"), [[0, 0, 0], [math.nan, 0, 0]]), "scene.toml: mesh[0].vertices[1][0]: must be finite"),
    ((("mesh", 0, "faces"), []), "scene.toml: mesh[0].faces: must have at least one face"),
    ((("mesh", 0, "faces"), [[0, 1, 9]]),
     "scene.toml: mesh[0].faces[0][2]: vertex index 9 out of range for 4 vertices"),
    ((("mesh", 0, "faces"), [[0, -1, 2]]),
     "scene.toml: mesh[0].faces[0][1]: vertex index -1 out of range for 4 vertices"),
    ((("mesh", 0, "faces"), [[0, 1]]), "scene.toml: mesh[0].faces[0]: expected 3 vertex indices, got 2"),
    ((("mesh", 0, "faces"), [[0, 1, 2.0]]), "scene.toml: mesh[0].faces[0][2]: expected an integer, got 2.0"),
    ((("mesh", 0, "normals"), "smooth"), 'scene.toml: mesh[0].normals: expected one of "vertex", "face", "file"'),
    ((("mesh", 0, "normals"), "file"), "scene.toml: mesh[0].vertex_normals: required key missing"),
    ((("mesh", 0, "vertex_normals"), TETRA_VERTICES),
     'scene.toml: mesh[0].vertex_normals: given, but normals is not "file"'),
    ((("mesh", 0, "vertex_normals"), TETRA_VERTICES[:3]),
     "scene.toml: mesh[0].vertex_normals: expected 4 normals (one per vertex), got 3"),
    ((("mesh", 0, "fit"), "yes"), 'scene.toml: mesh[0].fit: expected true or false, got "yes"'),
    ((("mesh", 0), {"vertices": [[1, 2, 3]] * 3, "faces": [[0, 1, 2]], "fit": True}),
     "scene.toml: mesh[0].fit: the vertices faces use are all at one point"),
    ((("mesh", 0, "matrix"), [[1, 0, 0, 0]] * 3),
     "scene.toml: mesh[0].matrix: expected 4 rows of 4 numbers, got 3 rows"),
    ((("mesh", 0, "matrix"), [[1, 0, 0, 0], [0, 1, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
     "scene.toml: mesh[0].matrix[1]: expected 4 numbers, got 3"),
    ((("mesh", 0, "matrix"), [[1, 0, 0, 0], [0, 1, "x", 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
     'scene.toml: mesh[0].matrix[1][2]: expected a number, got "x"'),
    ((("mesh", 0, "matrix"), [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]),
     "scene.toml: mesh[0].matrix: bottom row must be [0, 0, 0, 1] (affine)"),
    ((("mesh", 0, "matrix"), [[1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]),
     "scene.toml: mesh[0].matrix: upper 3x3 is singular or nearly so"),
    ((("mesh", 0, "material"), 3), "scene.toml: mesh[0].material: expected a table, got 3"),
    ((("mesh", 0, "material"), {"kd": [-0.1, 0, 0]}), "scene.toml: mesh[0].material.kd[0]: must be >= 0, got -0.1"),
    ((("mesh", 0, "material"), {"ka": [0, 0]}), "scene.toml: mesh[0].material.ka: expected 3 numbers, got 2"),
    ((("mesh", 0, "material"), {"shininess": -1}), "scene.toml: mesh[0].material.shininess: must be >= 0, got -1"),
    ((("mesh", 0, "material"), {"shininess": 1e308}),
     "scene.toml: mesh[0].material.shininess: 4 * shininess (the default blinn_shininess) overflows"),
    ((("mesh", 0, "material"), {"blinn_shininess": -2}),
     "scene.toml: mesh[0].material.blinn_shininess: must be >= 0, got -2"),
    ((("mesh", 0, "material"), {"roughness": 1}), "scene.toml: mesh[0].material.roughness: unknown key"),
    ((("light",), {"type": "ambient"}), "scene.toml: light: expected an array of tables ([[light]])"),
    ((("light", 0), "sun"), 'scene.toml: light[0]: expected a table, got "sun"'),
    ((("light", 0, "type"), DELETE), "scene.toml: light[0].type: required key missing"),
    ((("light", 0, "type"), "spot"),
     'scene.toml: light[0].type: expected one of "ambient", "point", "directional", got "spot"'),
    ((("light", 0, "position"), [0, 0, 0]), "scene.toml: light[0].position: not a key of an ambient light"),
    ((("light", 0, "diffuse"), [1, 1, 1]), "scene.toml: light[0].diffuse: not a key of an ambient light"),
    ((("light", 1, "direction"), [1, 1, 1]), "scene.toml: light[1].direction: not a key of a point light"),
    ((("light", 2, "attenuation"), [1, 0, 0]), "scene.toml: light[2].attenuation: not a key of a directional light"),
    ((("light", 2, "position"), [1, 0, 0]), "scene.toml: light[2].position: not a key of a directional light"),
    ((("light", 1, "cone"), 30), "scene.toml: light[1].cone: unknown key"),
    ((("light", 1, "position"), DELETE), "scene.toml: light[1].position: required key missing"),
    ((("light", 1, "attenuation"), [1, 0]), "scene.toml: light[1].attenuation: expected 3 numbers, got 2"),
    ((("light", 1, "attenuation"), [1, -0.5, 0]), "scene.toml: light[1].attenuation[1]: must be >= 0, got -0.5"),
    ((("light", 1, "attenuation"), [0, 0, 0]), "scene.toml: light[1].attenuation: must not be all zero"),
    ((("light", 1, "color"), [1, -1, 1]), "scene.toml: light[1].color[1]: must be >= 0, got -1"),
    ((("light", 1, "specular"), [1, 1, "x"]), 'scene.toml: light[1].specular[2]: expected a number, got "x"'),
    ((("light", 2, "direction"), DELETE), "scene.toml: light[2].direction: required key missing"),
    ((("light", 2, "direction"), [0, 0, 0]), "scene.toml: light[2].direction: must not be zero"),
    ((("light", 2, "direction"), [0, 0, math.inf]), "scene.toml: light[2].direction[2]: must be finite"),
]


@pytest.mark.parametrize("change, message", TABLE_ERRORS, ids=[message for _, message in TABLE_ERRORS])
def test_table_error(change, message):
    with pytest.raises(SceneError) as error:
        build(mutated(change))
    assert str(error.value).startswith(message)


def test_missing_scene_file(tmp_path):
    with pytest.raises(SceneError, match=r"^scene\.toml: cannot read scene file: No such file or directory"):
        load_scene(tmp_path / "scene.toml")


def test_scene_file_is_a_directory(tmp_path):
    (tmp_path / "scene.toml").mkdir()
    with pytest.raises(SceneError, match=r"^scene\.toml: cannot read scene file: Is a directory"):
        load_scene(tmp_path / "scene.toml")


@pytest.mark.parametrize("text, message", [
    ("[output\nwidth = 1", "scene.toml: invalid TOML: "),
    ("width = ", "scene.toml: invalid TOML: Invalid value"),
])
def test_invalid_toml(tmp_path, text, message):
    path = tmp_path / "scene.toml"
    path.write_text(text)
    with pytest.raises(SceneError) as error:
        load_scene(path)
    assert str(error.value).startswith(message)


def test_scene_file_not_utf8(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_bytes(b"a = \"\xff\"\n")
    with pytest.raises(SceneError, match=r"^scene\.toml: invalid TOML: not UTF-8"):
        load_scene(path)


def test_a_document_that_is_not_a_table():
    with pytest.raises(SceneError, match=r"^scene\.toml: expected a TOML document"):
        scene_from_table([1, 2], "scene.toml")


# ---------------------------------------------------------------------------------------------------------------
# Mesh files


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


# ---------------------------------------------------------------------------------------------------------------
# Normals and fit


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


# ---------------------------------------------------------------------------------------------------------------
# Option validators


def test_parse_size():
    assert parse_size("640x480") == (640, 480)
    assert parse_size("1X1") == (1, 1)
    for text in ("640", "640x", "x480", "640*480", "-1x5", "6.5x4", "640x480x3", "٦٤٠x480"):
        with pytest.raises(SceneError, match=r"^--size: expected WIDTHxHEIGHT"):
            parse_size(text)


def test_validate_size_and_shading_as_options():
    assert validate_size("scene.toml", (640, 480)) == (640, 480)
    with pytest.raises(SceneError, match=r"^scene\.toml: option size\.width: must be in 1\.\.16384, got 0"):
        validate_size("scene.toml", (0, 480))
    with pytest.raises(SceneError, match=r"^scene\.toml: option size: expected \(width, height\)"):
        validate_size("scene.toml", 640)
    with pytest.raises(SceneError, match=r'^scene\.toml: option method: expected one of'):
        validate_shading("scene.toml", {"method": "wire"}, key_prefix="option ")


def test_validate_code_built_camera_and_lights():
    camera = Camera(eye=(0, 0, 1), target=(0, 0, 0))
    assert validate_camera("scene.toml", camera) == camera
    with pytest.raises(SceneError, match=r"^scene\.toml: camera\.near: must be > 0, got 0"):
        validate_camera("scene.toml", Camera(eye=(0, 0, 1), target=(0, 0, 0), near=0))
    point = Light("point", position=(1, 2, 3), diffuse=(2, 2, 2))
    assert validate_lights("scene.toml", [point]) == (point,)
    for lights, message in [([Light("point")], r"light\[0\]\.position: required key missing"),
                            ([Light("ambient"), Light("directional", direction=(1, 0, 0), position=(0, 0, 0))],
                             r"light\[1\]\.position: not a key of a directional light"),
                            ([Light("spot")], r"light\[0\]\.type: expected one of"),
                            ([3], r"light\[0\]: expected a Light, got 3")]:
        with pytest.raises(SceneError, match=rf"^scene\.toml: {message}"):
            validate_lights("scene.toml", lights)


def test_scene_with_options():
    scene = build(BASE).with_options(size=(32, 16), method="flat", math=None)
    assert (scene.output.width, scene.output.height, scene.shading.method) == (32, 16, "flat")
    with pytest.raises(SceneError, match=r"^scene\.toml: option size\.height: must be in 1\.\.16384"):
        scene.with_options(size=(32, 0))
    with pytest.raises(SceneError, match=r"^scene\.toml: option samples: unknown key"):
        scene.with_options(samples=4)


# ---------------------------------------------------------------------------------------------------------------
# Fuzz: whatever the input, the loader returns a Scene or raises SceneError

FRAGMENTS = [
    "[output]", "width = 64", "height = 48", "width = 0", "height = 1.5", "background = [0, 0.5, 2]",
    "[camera]", "eye = [0, 0, 3]", "target = [0, 0, 0]", "up = [0, 0, 1]", "fov_y = inf", "near = nan",
    "far = -1", "[shading]", 'method = "flat"', "renormalize = 1", "[[mesh]]",
    "vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]", "faces = [[0, 1, 2]]", "faces = [[0, 1, 5]]",
    'normals = "file"', "vertex_normals = [[0, 0, 1], [0, 0, 1], [0, 0, 0]]", "fit = true",
    "matrix = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]", 'path = "missing.obj"', "[mesh.material]",
    "kd = [1, 2]", "shininess = 1e308", "[[light]]", 'type = "point"', 'type = "directional"',
    "position = [1, 2, 3]", "direction = [0, 0, 0]", "attenuation = [0, 0, 0]", "color = [true, 1, 1]",
    "x = 1979-05-27T07:32:00Z", "name = { a = 1 }", "a.b.c = []",
]
SCENE_KEYS = ["output", "camera", "shading", "mesh", "light", "width", "height", "background", "eye", "target",
              "up", "fov_y", "near", "far", "method", "vertices", "faces", "normals", "vertex_normals", "path",
              "fit", "matrix", "material", "kd", "shininess", "type", "position", "direction", "attenuation"]
LEAVES = (st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8)
          | st.sampled_from(["point", "ambient", "directional", "file", "face", "flat", "a.obj", ""]))
VALUES = st.recursive(LEAVES, lambda children: st.lists(children, max_size=5)
                      | st.dictionaries(st.sampled_from(SCENE_KEYS) | st.text(max_size=4), children, max_size=5),
                      max_leaves=25)
FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
# BASE with every optional key present, so mutations reach them too; mesh[1] reads a file written per example.
FUZZ_BASE = mutated((("output", "background"), [0, 0, 0.5]), (("camera", "up"), [0, 1, 0]),
                    (("camera", "fov_y"), 45), (("camera", "near"), 0.1), (("camera", "far"), 100),
                    (("shading",), {"method": "flat", "renormalize": True}), (("light", 1, "attenuation"), [1, 0, 0]),
                    (("mesh", 0, "material"), {"kd": [1, 0, 0], "shininess": 8}), (("mesh", 0, "fit"), True),
                    (("mesh", 0, "matrix"), np.eye(4).tolist()))
FUZZ_BASE["mesh"].append({"path": "tetra.obj", "normals": "vertex"})


TOP_LEVEL = ("output", "camera", "shading", "mesh", "light")
# a key path's first part: a bare key, or a quoted one (JSON spelling), which a long key has cut short by "..."
MESSAGE = re.compile(r'scene\.toml: (?P<root>"(?:[^"\\]|\\.)*(?:"|\.\.\.)|[^.\[:\n]+)[^\n]*?: \S[^\n]*')


def spelled(key: str, root: str) -> bool:
    """Whether a message's key `root` names `key`: bare, quoted, or quoted and cut short."""
    quoted = json.dumps(key)
    return root in (key, quoted) or (root.endswith("...") and quoted.startswith(root[:-3]))


def only_scene_errors(load, keys: Iterable[str]) -> None:
    """load() returns a Scene or raises a SceneError of the one message shape, `scene.toml: <key path>: <what>`,
    on one line, whose key path starts at one of `keys` (the input's), a top-level table, or "invalid TOML"."""
    try:
        load()
    except SceneError as error:
        message = str(error)
        match = MESSAGE.fullmatch(message)
        assert match, f"not one line of the shape 'scene.toml: key: what': {message!r}"
        root = match["root"]
        assert root == "invalid TOML" or any(spelled(key, root) for key in (*TOP_LEVEL, *keys)), \
            f"names no key of the input: {message!r}"
        assert "Traceback" not in message and " object at 0x" not in message, message


def toml_keys(text: str) -> list[str]:
    """The keys a TOML text spells (before each "=" of a line, and in its table headers), bare or quoted."""
    keys = []
    for line in text.splitlines():
        for part in re.split(r"[\[\].=]", line.split("=", 1)[0] if "=" in line else line):
            part = part.strip()
            keys.append(part)
            if len(part) >= 2 and part[0] == part[-1] and part[0] in "\"'":
                keys.append(part[1:-1])
    return keys


def key_paths(value: Any, path: tuple = ()) -> list[tuple]:
    """Every key path in a nested structure, inner nodes included."""
    paths = [path] if path else []
    items = value.items() if isinstance(value, dict) else enumerate(value) if isinstance(value, list) else ()
    for key, child in items:
        paths += key_paths(child, (*path, key))
    return paths


@FUZZ
@given(st.lists(st.sampled_from(FRAGMENTS) | st.text(max_size=12), max_size=25).map("\n".join))
def test_fuzz_toml_text(text):
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / "scene.toml"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            only_scene_errors(lambda: load_scene(path), toml_keys(text))


@FUZZ
@given(st.dictionaries(st.sampled_from(SCENE_KEYS[:5]) | st.text(max_size=4), VALUES, max_size=6))
def test_fuzz_random_tables(table):
    with tempfile.TemporaryDirectory() as directory:
        only_scene_errors(lambda: scene_from_table(table, Path(directory) / "scene.toml"), table)


@FUZZ
@given(st.data())
def test_fuzz_mutated_valid_scene(data):
    table = copy.deepcopy(FUZZ_BASE)
    for _ in range(data.draw(st.integers(1, 3))):
        paths = key_paths(table)
        if not paths:
            break
        path = data.draw(st.sampled_from(paths))
        parent = table
        for key in path[:-1]:
            parent = parent[key]
        if data.draw(st.booleans()):
            del parent[path[-1]]
        else:
            parent[path[-1]] = data.draw(VALUES)
    with tempfile.TemporaryDirectory() as directory:
        (Path(directory) / "tetra.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\n"
                                                   "f 1//1 3//1 2//1\nf 1//1 2//1 4//1\n")
        only_scene_errors(lambda: scene_from_table(table, Path(directory) / "scene.toml"), table)
