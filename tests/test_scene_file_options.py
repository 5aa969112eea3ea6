"""The validators that check what comes from elsewhere than the scene file, with the scene file's messages:
--size, render options (size, shading) given to a scene, and a camera and lights built in code."""
from __future__ import annotations

import pytest

from clshade.errors import SceneError
from clshade.scene import Camera, Light
from clshade.scenefile import parse_size, validate_camera, validate_lights, validate_shading, validate_size
from tests.scene_tables import BASE, build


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
    assert scene.with_options(samples=4, sample_shading="pixel").output.samples == 4
    assert scene.with_options(samples=4, sample_shading="pixel").shading.sample_shading == "pixel"
    with pytest.raises(SceneError, match=r"^scene\.toml: option samples: must be 1, 4 or 16, got 8"):
        scene.with_options(samples=8)
    with pytest.raises(SceneError, match=r"^scene\.toml: option sample_shading: expected one of"):
        scene.with_options(sample_shading="edge")
