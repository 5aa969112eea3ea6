"""The scene loader's defaults and the values it reads: what a minimal scene gets for every key left out, every
setting read as written (integers as floats, a model matrix row-major), and mesh paths resolved against the
scene file's directory, not the working directory."""
from __future__ import annotations

import numpy as np
import trimesh

from clshade.scene import Camera, Material, Shading
from clshade.scenefile import load_scene
from tests.scene_tables import BASE, TETRA_FACES, TETRA_VERTICES, build, mutated, write_scene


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
