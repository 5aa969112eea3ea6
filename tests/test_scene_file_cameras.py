"""The `[camera]` table's three forms (docs/scene-format.md, "Cameras"): perspective, orthographic and OpenCV's
calibrated pinhole. Each bad value and each mix of two forms is one `scene.toml: camera.key: what` message; each
good form loads into the Camera fields it names; a code-built Camera (`Camera.from_opencv`) is held to the same
rules; `--size` rescales OpenCV intrinsics as a resize does. Rendering of the forms is tested elsewhere."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from clshade.errors import SceneError
from clshade.scene import Camera
from clshade.scenefile import load_scene, validate_camera
from tests.scene_tables import build, mutated

EYE, TARGET = [0, 0.5, 3], [0, 0, 0]
ORTHO = {"projection": "orthographic", "eye": EYE, "target": TARGET, "ortho_height": 2}
IDENTITY = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
# the camera at (0, 0, 3) looking at the origin, OpenCV's axes: x right, y down, z forward (world -z)
LOOK_DOWN_Z = [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 3], [0, 0, 0, 1]]
K = [50, 40, 31.5, 23.5]
OPENCV = {"intrinsics": K, "world_to_camera": LOOK_DOWN_Z}
C45, S45 = math.cos(math.pi / 4), math.sin(math.pi / 4)


def scene_text(camera: str) -> str:
    """A 16 x 12 scene file's text with these [camera] lines."""
    return ("[output]\nwidth = 16\nheight = 12\n[camera]\n" + camera
            + "[[mesh]]\nvertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]\nfaces = [[0, 1, 2]]\n")


def with_rotation(rotation: list[list[float]], t: tuple = (0, 0, 3)) -> dict:
    """The OpenCV camera table with world_to_camera [rotation | t]."""
    rows = [[*row, t[i]] for i, row in enumerate(rotation)] + [[0, 0, 0, 1]]
    return {"intrinsics": K, "world_to_camera": rows}


def with_row(i: int, row: list) -> dict:
    """The OpenCV camera table with row i of world_to_camera replaced."""
    rows = [list(r) for r in LOOK_DOWN_Z]
    rows[i] = row
    return {"intrinsics": K, "world_to_camera": rows}


CAMERA_ERRORS = [
    # which form: keys of two forms
    ({"eye": EYE, "target": TARGET, "ortho_height": 2},
     "scene.toml: camera.ortho_height: not a key of the perspective camera form "
     '(projection, eye, target, up, fov_y, near, far); it needs projection = "orthographic"'),
    ({"eye": EYE, "target": TARGET, "projection": "perspective", "ortho_height": 2},
     "scene.toml: camera.ortho_height: not a key of the perspective camera form"),
    ({**ORTHO, "fov_y": 30},
     "scene.toml: camera.fov_y: not a key of the orthographic camera form "
     "(projection, eye, target, up, ortho_height, near, far)"),
    ({**OPENCV, "fov_y": 45},
     "scene.toml: camera.fov_y: not a key of the OpenCV camera form (intrinsics, world_to_camera, near, far)"),
    ({"eye": EYE, **OPENCV}, "scene.toml: camera.eye: not a key of the OpenCV camera form"),
    ({**OPENCV, "up": [0, 1, 0]}, "scene.toml: camera.up: not a key of the OpenCV camera form"),
    ({**OPENCV, "projection": "perspective"}, "scene.toml: camera.projection: not a key of the OpenCV camera form"),
    ({**OPENCV, "ortho_height": 2}, "scene.toml: camera.ortho_height: not a key of the OpenCV camera form"),
    ({**ORTHO, "intrinsics": K}, "scene.toml: camera.projection: not a key of the OpenCV camera form"),
    ({"eye": EYE, "target": TARGET, "world_to_camera": LOOK_DOWN_Z},
     "scene.toml: camera.eye: not a key of the OpenCV camera form"),
    # projection
    ({"eye": EYE, "target": TARGET, "projection": "fisheye"},
     'scene.toml: camera.projection: expected one of "perspective", "orthographic", got "fisheye"'),
    ({"eye": EYE, "target": TARGET, "projection": 1},
     'scene.toml: camera.projection: expected one of "perspective", "orthographic", got 1'),
    ({"eye": EYE, "target": TARGET, "projection": "Orthographic"}, "scene.toml: camera.projection: expected one of"),
    # orthographic
    ({"projection": "orthographic", "eye": EYE, "target": TARGET},
     "scene.toml: camera.ortho_height: required key missing"),
    ({**ORTHO, "ortho_height": 0}, "scene.toml: camera.ortho_height: must be > 0, got 0"),
    ({**ORTHO, "ortho_height": -2.5}, "scene.toml: camera.ortho_height: must be > 0, got -2.5"),
    ({**ORTHO, "ortho_height": math.inf}, "scene.toml: camera.ortho_height: must be finite, got inf"),
    ({**ORTHO, "ortho_height": math.nan}, "scene.toml: camera.ortho_height: must be finite, got nan"),
    ({**ORTHO, "ortho_height": "2"}, 'scene.toml: camera.ortho_height: expected a number, got "2"'),
    ({**ORTHO, "ortho_height": True}, "scene.toml: camera.ortho_height: expected a number, got true"),
    ({k: v for k, v in ORTHO.items() if k != "eye"}, "scene.toml: camera.eye: required key missing"),
    ({**ORTHO, "target": EYE}, "scene.toml: camera.target: must differ from camera.eye"),
    ({**ORTHO, "up": [0, 0, 0]}, "scene.toml: camera.up: must not be zero"),
    ({**ORTHO, "up": [0, -1, -6]}, "scene.toml: camera.up: parallel to target - eye"),
    ({**ORTHO, "near": 0}, "scene.toml: camera.near: must be > 0, got 0"),
    ({**ORTHO, "near": 5, "far": 5}, "scene.toml: camera.far: must be > camera.near (5.0), got 5.0"),
    # OpenCV: both keys once either is given
    ({"intrinsics": K}, "scene.toml: camera.world_to_camera: required key missing"),
    ({"world_to_camera": LOOK_DOWN_Z}, "scene.toml: camera.intrinsics: required key missing"),
    ({**OPENCV, "near": -1}, "scene.toml: camera.near: must be > 0, got -1"),
    ({**OPENCV, "far": 0.05}, "scene.toml: camera.far: must be > camera.near (0.1), got 0.05"),
    ({**OPENCV, "zoom": 2}, "scene.toml: camera.zoom: unknown key"),
    # OpenCV: intrinsics
    ({**OPENCV, "intrinsics": 50}, "scene.toml: camera.intrinsics: expected an array of 4 numbers, got 50"),
    ({**OPENCV, "intrinsics": [50, 50, 32]},
     "scene.toml: camera.intrinsics: expected 4 numbers (fx, fy, cx, cy), got 3"),
    ({**OPENCV, "intrinsics": [[50, 0, 32], [0, 50, 24], [0, 0, 1]]},
     "scene.toml: camera.intrinsics: expected 4 numbers (fx, fy, cx, cy), got 3"),
    ({**OPENCV, "intrinsics": [0, 40, 31.5, 23.5]}, "scene.toml: camera.intrinsics[0]: fx must be > 0, got 0"),
    ({**OPENCV, "intrinsics": [50, -40, 31.5, 23.5]}, "scene.toml: camera.intrinsics[1]: fy must be > 0, got -40"),
    ({**OPENCV, "intrinsics": [50, 40, math.nan, 23.5]}, "scene.toml: camera.intrinsics[2]: must be finite, got nan"),
    ({**OPENCV, "intrinsics": [50, 40, 31.5, math.inf]}, "scene.toml: camera.intrinsics[3]: must be finite, got inf"),
    ({**OPENCV, "intrinsics": [50, True, 31.5, 23.5]},
     "scene.toml: camera.intrinsics[1]: expected a number, got true"),
    ({**OPENCV, "intrinsics": [10 ** 400, 40, 31.5, 23.5]}, "scene.toml: camera.intrinsics[0]: out of float64's range"),
    # OpenCV: world_to_camera's shape and numbers
    ({**OPENCV, "world_to_camera": "identity"},
     'scene.toml: camera.world_to_camera: expected an array of 4 rows of 4 numbers, got "identity"'),
    ({**OPENCV, "world_to_camera": LOOK_DOWN_Z[:3]},
     "scene.toml: camera.world_to_camera: expected 4 rows of 4 numbers, got 3 rows"),
    (with_row(1, [0, -1, 0]), "scene.toml: camera.world_to_camera[1]: expected 4 numbers, got 3"),
    (with_row(2, [0, 0, -1, "3"]), 'scene.toml: camera.world_to_camera[2][3]: expected a number, got "3"'),
    (with_row(0, [1, 0, math.nan, 0]), "scene.toml: camera.world_to_camera[0][2]: must be finite, got nan"),
    (with_row(3, [0, 0, 1, 1]),
     "scene.toml: camera.world_to_camera: bottom row must be [0, 0, 0, 1], got [0.0, 0.0, 1.0, 1.0]"),
    (with_row(3, [0, 0, 0, 2]), "scene.toml: camera.world_to_camera: bottom row must be [0, 0, 0, 1]"),
    # OpenCV: R must be a rotation
    (with_rotation([[1, 0, 0], [0, 1, 0], [0, 0, -1]]),
     "scene.toml: camera.world_to_camera: det R = -1: a reflection, not a rotation"),
    (with_rotation([[-1, 0, 0], [0, -1, 0], [0, 0, -1]]),
     "scene.toml: camera.world_to_camera: det R = -1: a reflection, not a rotation"),
    (with_rotation([[2, 0, 0], [0, 2, 0], [0, 0, 2]]),
     "scene.toml: camera.world_to_camera: R (the upper 3x3) is not a rotation (|R R^T - I| = 3 > 1e-06)"),
    (with_rotation([[1, 0, 0], [0, 1.015, 0], [0, 0, 1]]),
     "scene.toml: camera.world_to_camera: R (the upper 3x3) is not a rotation (|R R^T - I| = 0.0302 > 1e-06)"),
    (with_rotation([[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]),
     "scene.toml: camera.world_to_camera: R (the upper 3x3) is not a rotation"),
    (with_rotation([[0, 0, 0], [0, 0, 0], [0, 0, 0]]),
     "scene.toml: camera.world_to_camera: R (the upper 3x3) is not a rotation (|R R^T - I| = 1 > 1e-06)"),
    (with_rotation([[1 + 2e-6, 0, 0], [0, 1, 0], [0, 0, 1]]),
     "scene.toml: camera.world_to_camera: R (the upper 3x3) is not a rotation (|R R^T - I| = 4e-06 > 1e-06)"),
    (with_rotation([[1e200, 1e200, 0], [-1e200, 1e200, 0], [0, 0, 1]]),
     "scene.toml: camera.world_to_camera: R (the upper 3x3) is not a rotation (|R R^T - I| = inf > 1e-06)"),
    (with_rotation([[C45, -S45, 0], [S45, C45, 0], [0, 0, 1]], t=(1.7e308, 1.7e308, 0)),
     "scene.toml: camera.world_to_camera: the camera centre -R^T t overflows float64"),
]


@pytest.mark.parametrize("camera, message", CAMERA_ERRORS, ids=[message[12:80] for _, message in CAMERA_ERRORS])
def test_camera_error(camera, message):
    with pytest.raises(SceneError) as error:
        build(mutated((("camera",), camera)))
    assert str(error.value).startswith(message)
    assert "\n" not in str(error.value)


def test_almost_orthonormal_rotation_is_a_rotation():
    # float rounding of a rotation written with a few digits stays within 1e-6
    camera = build(mutated((("camera",), with_rotation([[0.7071068, -0.7071068, 0], [0.7071068, 0.7071068, 0],
                                                        [0, 0, 1]])))).camera
    assert camera.intrinsics == tuple(float(k) for k in K)


# -- good tables of each form


def test_perspective_form_with_projection_given():
    camera = build(mutated((("camera",), {"projection": "perspective", "eye": EYE, "target": TARGET, "fov_y": 30,
                                          "near": 0.5, "far": 9}))).camera
    assert camera == Camera(eye=(0.0, 0.5, 3.0), target=(0.0, 0.0, 0.0), fov_y=30.0, near=0.5, far=9.0)
    assert (camera.projection, camera.ortho_height, camera.intrinsics, camera.world_to_camera) == \
        ("perspective", None, None, None)


def test_orthographic_form():
    camera = build(mutated((("camera",), {**ORTHO, "up": [1, 1, 0], "near": 1, "far": 7}))).camera
    assert (camera.projection, camera.ortho_height) == ("orthographic", 2.0)
    assert (camera.eye, camera.target, camera.up, camera.near, camera.far) == \
        ((0.0, 0.5, 3.0), (0.0, 0.0, 0.0), (1.0, 1.0, 0.0), 1.0, 7.0)
    assert (camera.intrinsics, camera.world_to_camera) == (None, None)


def test_opencv_form_derives_eye_target_and_up():
    camera = build(mutated((("camera",), {**OPENCV, "near": 0.5, "far": 20}))).camera
    assert camera.intrinsics == (50.0, 40.0, 31.5, 23.5)
    assert camera.world_to_camera == tuple(tuple(float(v) for v in row) for row in LOOK_DOWN_Z)
    assert (camera.near, camera.far, camera.projection, camera.ortho_height) == (0.5, 20.0, "perspective", None)
    # the camera centre -R^T t, the axis point nearest the origin, and -R^T y
    np.testing.assert_array_equal(camera.eye, [0, 0, 3])
    np.testing.assert_array_equal(camera.target, [0, 0, 0])
    np.testing.assert_array_equal(camera.up, [0, 1, 0])


def test_opencv_form_from_a_toml_file(tmp_path):
    path = tmp_path / "scene.toml"
    path.write_text(scene_text("intrinsics = [50, 40, 31.5, 23.5]\n"
                               "world_to_camera = [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 3], [0, 0, 0, 1]]\n"))
    camera = load_scene(path).camera
    assert camera.intrinsics == (50.0, 40.0, 31.5, 23.5)
    np.testing.assert_array_equal(camera.eye, [0, 0, 3])


# -- code-built cameras


def test_from_opencv_refuses_skew():
    with pytest.raises(SceneError, match=r"^<camera>: K\[0\]\[1\]: skew is not supported"):
        Camera.from_opencv([[50, 0.5, 31.5], [0, 40, 23.5], [0, 0, 1]], LOOK_DOWN_Z)


def test_validate_camera_accepts_from_opencv():
    K3 = [[50, 0, 31.5], [0, 40, 23.5], [0, 0, 1]]
    camera = Camera.from_opencv(K3, np.array(LOOK_DOWN_Z, dtype=float)[:3], near=0.5, far=20)
    assert validate_camera("scene.toml", camera) == camera
    assert camera == build(mutated((("camera",), {**OPENCV, "near": 0.5, "far": 20}))).camera


def test_validate_camera_derives_an_opencv_eye_again():
    camera = Camera.from_opencv(K, LOOK_DOWN_Z)
    assert validate_camera("scene.toml", replace(camera, eye=(9.0, 9.0, 9.0), fov_y=10.0)) == camera


def test_validate_camera_accepts_orthographic():
    camera = Camera(eye=(0, 0, 5), target=(0, 0, 0), projection="orthographic", ortho_height=3)
    assert validate_camera("scene.toml", camera) == camera


ROTATION_1 = [[0.6, 0.8, 0, 1], [-0.8, 0.6, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]]
CODE_BUILT_ERRORS = [
    (Camera.from_opencv(K, [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 3]]),
     "scene.toml: camera.world_to_camera: det R = -1: a reflection, not a rotation"),
    (Camera.from_opencv([0, 40, 31.5, 23.5], ROTATION_1), "scene.toml: camera.intrinsics[0]: fx must be > 0, got 0"),
    (Camera.from_opencv(K, ROTATION_1, near=2, far=1), "scene.toml: camera.far: must be > camera.near (2"),
    (replace(Camera.from_opencv(K, ROTATION_1), projection="orthographic"),
     "scene.toml: camera.projection: not a key of the OpenCV camera form"),
    (replace(Camera.from_opencv(K, ROTATION_1), ortho_height=2.0),
     "scene.toml: camera.ortho_height: not a key of the OpenCV camera form"),
    (replace(Camera.from_opencv(K, ROTATION_1), world_to_camera=None),
     "scene.toml: camera.world_to_camera: required key missing"),
    (Camera(eye=(0, 0, 5), target=(0, 0, 0), world_to_camera=tuple(map(tuple, ROTATION_1))),
     "scene.toml: camera.intrinsics: required key missing"),
    (Camera(eye=(0, 0, 5), target=(0, 0, 0), ortho_height=2.0),
     "scene.toml: camera.ortho_height: not a key of the perspective camera form"),
    (Camera(eye=(0, 0, 5), target=(0, 0, 0), projection="orthographic"),
     "scene.toml: camera.ortho_height: required key missing"),
    (Camera(eye=(0, 0, 5), target=(0, 0, 0), projection="fisheye"),
     'scene.toml: camera.projection: expected one of "perspective", "orthographic", got "fisheye"'),
    (Camera(eye=(0, 0, 5), target=(0, 0, 0), projection="orthographic", ortho_height=-1.0),
     "scene.toml: camera.ortho_height: must be > 0, got -1.0"),
    ("camera", "scene.toml: camera: expected a Camera, got "),
]


@pytest.mark.parametrize("camera, message", CODE_BUILT_ERRORS, ids=[m[12:80] for _, m in CODE_BUILT_ERRORS])
def test_validate_camera_error(camera, message):
    with pytest.raises(SceneError) as error:
        validate_camera("scene.toml", camera)
    assert str(error.value).startswith(message)


# -- the size option


def test_size_rescales_opencv_intrinsics_as_a_resize_does():
    scene = build(mutated((("camera",), OPENCV)))   # 64 x 48
    for (width, height), expected in [((128, 96), (100.0, 80.0, 63.5, 47.5)),
                                      ((32, 96), (25.0, 80.0, 15.5, 47.5)),
                                      ((64, 48), tuple(map(float, K)))]:
        camera = scene.with_options(size=(width, height)).camera
        assert camera.intrinsics == pytest.approx(expected, rel=1e-15)
        assert (camera.world_to_camera, camera.eye, camera.near) == \
            (scene.camera.world_to_camera, scene.camera.eye, scene.camera.near)
    # the same rule both ways: back to the original size gives the original K
    back = scene.with_options(size=(100, 30)).with_options(size=(64, 48)).camera
    assert back.intrinsics == pytest.approx(scene.camera.intrinsics, rel=1e-14)


@pytest.mark.parametrize("camera", [{"eye": EYE, "target": TARGET, "fov_y": 30}, ORTHO], ids=["fov", "orthographic"])
def test_size_leaves_fov_and_orthographic_cameras(camera):
    scene = build(mutated((("camera",), camera)))
    assert scene.with_options(size=(200, 20)).camera == scene.camera


# -- the command line


@pytest.mark.parametrize("camera, message", [
    ("intrinsics = [20, 20, 7.5, 5.5]\nworld_to_camera = [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 3], [0, 0, 0, 1]]\n",
     "scene.toml: camera.world_to_camera: det R = -1: a reflection, not a rotation"),
    ("intrinsics = [20, 20, 7.5, 5.5]\nworld_to_camera = [[1, 0, 0, 0], [0, -1, 0, 0], [0, 0, -1, 3], [0, 0, 0, 1]]\n"
     "fov_y = 40\n", "scene.toml: camera.fov_y: not a key of the OpenCV camera form"),
    ('eye = [0, 0, 3]\ntarget = [0, 0, 0]\northo_height = 2\n',
     "scene.toml: camera.ortho_height: not a key of the perspective camera form"),
    ('projection = "orthographic"\neye = [0, 0, 3]\ntarget = [0, 0, 0]\northo_height = -2\n',
     "scene.toml: camera.ortho_height: must be > 0, got -2"),
], ids=["reflection", "fov_y with intrinsics", "ortho_height without projection", "ortho_height negative"])
def test_cli_names_the_camera_key(tmp_path, cli_error, camera, message):
    path = tmp_path / "scene.toml"
    path.write_text(scene_text(camera))
    line = cli_error("render", path, "-o", tmp_path / "out.png")
    assert line.startswith(message), line
    assert not (tmp_path / "out.png").exists()
