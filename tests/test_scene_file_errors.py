"""Every documented error of a scene file, with the key it names: each bad value of each table as one
`scene.toml: key: what` message (a SceneError), and a scene file that is missing, a directory, not TOML or not
UTF-8."""
from __future__ import annotations

import math

import pytest

from clshade.errors import SceneError
from clshade.scenefile import load_scene, scene_from_table
from tests.scene_tables import DELETE, TETRA_VERTICES, build, mutated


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
    ((("shading",), {"sample_shading": "fragment"}),
     'scene.toml: shading.sample_shading: expected one of "sample", "pixel", got "fragment"'),
    ((("output", "samples"), 8), "scene.toml: output.samples: must be 1, 4 or 16, got 8"),
    ((("output", "samples"), 4.0), "scene.toml: output.samples: expected an integer"),
    ((("output", "samples"), True), "scene.toml: output.samples: expected an integer"),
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
