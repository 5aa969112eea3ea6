"""The Renderer's life cycle: repeated frames, camera and light updates without re-uploads or rebuilds."""
import dataclasses

import numpy as np
import pytest

import clshade
from clshade import Renderer, SceneError
from clshade.scene import Camera, Light
from tests.scenes import torus_scene


def test_update_moves_the_camera_and_changes_lights_without_rebuilding(device):
    scene = torus_scene(64)
    renderer = Renderer(scene, device=device)
    renderer.render()
    builds, positions = renderer.device.builds, renderer._positions
    camera = Camera(eye=(2.0, 1.0, 2.0), target=(0.0, 0.2, 0.0), fov_y=40.0)
    # the same kinds of light as before, moved and recoloured: the specialized kernels still fit
    lights = [dataclasses.replace(light, color=(0.5, 0.6, 0.7), diffuse=(0.9, 0.9, 0.9), specular=(0.5, 0.5, 0.5))
              for light in scene.lights]
    lights[1] = dataclasses.replace(lights[1], position=(-1.0, 3.0, 1.0))
    renderer.update(camera=camera, lights=lights)
    moved = renderer.render()
    assert renderer.device.builds == builds and renderer._positions is positions
    fresh = Renderer(dataclasses.replace(scene, camera=camera, lights=tuple(lights)), device=device).render()
    np.testing.assert_array_equal(moved, fresh)


def test_new_kinds_of_light_rebuild_only_the_specialized_kernels(device):
    scene = torus_scene(32)
    one_light = [Light("directional", direction=(0.0, 1.0, 0.0))]
    for kernels, rebuilds in (("specialized", True), ("generic", False)):
        renderer = Renderer(scene, device=device, kernels=kernels)
        renderer.render()
        builds = renderer.device.builds
        renderer.update(lights=one_light)
        renderer.render()
        assert (renderer.device.builds > builds) == rebuilds, kernels


def test_update_validates_like_the_scene_file(device):
    renderer = Renderer(torus_scene(16), device=device)
    with pytest.raises(SceneError, match="camera.near"):
        renderer.update(camera=Camera(eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), near=-1.0))
    with pytest.raises(SceneError, match=r"light\[0\].direction"):
        renderer.update(lights=[Light("directional", direction=(0.0, 0.0, 0.0))])


def test_render_options_and_size(device):
    scene = torus_scene(64)
    image = clshade.render(scene, size=(40, 30), method="gouraud", model="blinn-phong", device=str(device.index))
    assert image.shape == (30, 40, 3) and image.dtype == np.float32
    assert clshade.render(scene, size=(40, 30), dtype=np.uint8, device=str(device.index)).dtype == np.uint8
    with pytest.raises(SceneError, match="method"):
        clshade.render(scene, method="toon")
    with pytest.raises(ValueError, match="dtype"):
        Renderer(scene, device=device).render(dtype=np.float64)


@pytest.mark.parametrize("options", [{"precision": "float64"}, {"math": "fast"}, {"kernels": "generic"}])
def test_every_shading_option_renders_the_same_picture(device, options):
    scene = torus_scene(96)
    renderer = Renderer(scene, device=device)
    if options.get("precision") == "float64" and not device.has_fp64:
        with pytest.raises(clshade.DeviceError, match="cl_khr_fp64"):
            renderer.render(**options)
        return
    assert clshade.compare(renderer.render(**options), renderer.render()).ssim > 0.999


def test_a_frame_too_large_for_the_device_is_refused_before_allocating(device, monkeypatch):
    scene = torus_scene(16).with_options(size=(16384, 4096))
    monkeypatch.setattr(type(device.device), "global_mem_size", property(lambda self: 2 ** 30), raising=False)
    with pytest.raises(clshade.DeviceError, match="MiB of device memory"):
        Renderer(scene, device=device)
