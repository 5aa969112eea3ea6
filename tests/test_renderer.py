"""The Renderer's life cycle: repeated frames, camera and light updates without re-uploads or rebuilds."""
import dataclasses

import numpy as np
import pytest

import clshade
from clshade import Renderer, SceneError
from clshade.device import ComputeDevice
from clshade.meshes import make_mesh
from clshade.scene import Camera, Light, Material
from clshade.stages import stages_of
from tests.matching import assert_matches_reference
from tests.scenes import THREE_LIGHTS, scene_of, torus_scene


def test_update_moves_the_camera_and_changes_lights_without_rebuilding(device):
    scene = torus_scene(64)
    renderer = Renderer(scene, device=device)
    renderer.render()
    builds, positions = renderer.device.builds, renderer.buffers.named["object_positions"]
    camera = Camera(eye=(2.0, 1.0, 2.0), target=(0.0, 0.2, 0.0), fov_y=40.0)
    # the same kinds of light as before, moved and recoloured: the specialized kernels still fit
    lights = [dataclasses.replace(light, color=(0.5, 0.6, 0.7), diffuse=(0.9, 0.9, 0.9), specular=(0.5, 0.5, 0.5))
              for light in scene.lights]
    lights[1] = dataclasses.replace(lights[1], position=(-1.0, 3.0, 1.0))
    renderer.update(camera=camera, lights=lights)
    moved = renderer.render()
    assert renderer.device.builds == builds and renderer.buffers.named["object_positions"] is positions
    fresh = Renderer(dataclasses.replace(scene, camera=camera, lights=tuple(lights)), device=device).render()
    np.testing.assert_array_equal(moved, fresh)


def test_renderers_sharing_a_device_keep_their_own_kernel_arguments(device):
    # A ComputeDevice's built programs serve several renderers, and a renderer sets a kernel's arguments only
    # where they changed since its last frame. Frames of two sizes, interleaved, with the camera moved in between
    # (a stale frame would pass a test that draws the same picture twice).
    compute = ComputeDevice(device)
    small, large = torus_scene(32), torus_scene(48)
    moved = dataclasses.replace(small, camera=Camera(eye=(2.0, 1.0, 2.0), target=(0.0, 0.2, 0.0), fov_y=40.0))
    first, other = Renderer(small, device=compute), Renderer(large, device=compute)
    np.testing.assert_array_equal(first.render(), Renderer(small, device=device).render())
    np.testing.assert_array_equal(other.render(), Renderer(large, device=device).render())
    first.update(camera=moved.camera)
    np.testing.assert_array_equal(first.render(), Renderer(moved, device=device).render())
    np.testing.assert_array_equal(other.render(), Renderer(large, device=device).render())


def test_frames_of_every_variant_interleaved_with_updates_are_a_fresh_renderers(device):
    # A Renderer keeps each variant's commands, kernel arguments set, until a buffer changes; the variants share
    # kernels (setup, binning). Every method and output, interleaved, before and after the camera and a light
    # move, must draw what a new Renderer draws.
    scene = torus_scene(32)
    renderer = Renderer(scene, device=device)
    camera = Camera(eye=(2.0, 1.0, 2.0), target=(0.0, 0.2, 0.0), fov_y=40.0)
    lights = list(scene.lights)
    lights[1] = dataclasses.replace(lights[1], position=(-1.0, 3.0, 1.0))
    for current in (scene, dataclasses.replace(scene, camera=camera, lights=tuple(lights))):
        fresh = Renderer(current, device=device)
        for method in ("flat", "gouraud", "phong"):
            for dtype in (np.float32, np.uint8):
                np.testing.assert_array_equal(renderer.render(method=method, dtype=dtype),
                                              fresh.render(method=method, dtype=dtype), err_msg=f"{method} {dtype}")
            np.testing.assert_array_equal(renderer.triangle_ids(method=method), fresh.triangle_ids(method=method))
        renderer.update(camera=camera, lights=lights)


def test_new_kinds_of_light_rebuild_only_the_specialized_kernels(device):
    # The programs a frame needs are its stages' (source, options); a build happens where the process has not
    # built one of them yet (ComputeDevice.builds counts those, across renderers), so what is asked here is
    # whether the programs change: for the specialized kernels and for them alone.
    scene = torus_scene(32)
    one_light = [Light("directional", direction=(0.0, 1.0, 0.0))]
    for kernels, rebuilds in (("specialized", True), ("generic", False)):
        renderer = Renderer(scene, device=device, kernels=kernels)
        before = programs_of(renderer)
        image = renderer.render()
        renderer.update(lights=one_light)
        assert (programs_of(renderer) != before) == rebuilds, kernels
        assert not np.array_equal(renderer.render(), image)
        assert programs_of(renderer) <= set(renderer.device._programs), kernels


def programs_of(renderer: Renderer) -> set:
    """The (source, options) of the programs a colour frame of the renderer's scene needs."""
    variant = renderer.variant()
    return {(stage.source, tuple(stage.options(variant, ("color",)))) for stage in stages_of(variant)}


def test_a_repeated_option_is_checked_by_its_value_and_type(device):
    # render() keeps each set of options' variant: renormalize=1 equals True as a key, and is still refused
    renderer = Renderer(torus_scene(16), device=device)
    renderer.render(renormalize=True)
    with pytest.raises(SceneError, match="option renormalize"):
        renderer.render(renormalize=1)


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
def test_every_shading_option_renders_the_reference_picture(device, options):
    # each option held to the reference, not to the default build: they share lighting.h, so agreeing with
    # each other would prove no equation; fast math's native_ functions get 2e-2 (as in test_extremes)
    renderer = Renderer(torus_scene(96), device=device)
    if options.get("precision") == "float64" and not device.has_fp64:
        with pytest.raises(clshade.DeviceError, match="cl_khr_fp64"):
            renderer.render(**options)
        return
    assert_matches_reference(renderer, max_abs=2e-2 if "math" in options else 2e-3, **options)


def test_a_frame_too_large_for_the_device_is_refused_before_allocating(device, monkeypatch):
    scene = torus_scene(16).with_options(size=(16384, 4096))
    monkeypatch.setattr(type(device.device), "global_mem_size", property(lambda self: 2 ** 30), raising=False)
    with pytest.raises(clshade.DeviceError, match="MiB of device memory"):
        Renderer(scene, device=device)


def test_frames_that_outgrow_the_clipped_and_binned_buffers_are_drawn_again_larger(device):
    # A floor of strips reaching from behind the eye into the distance: the near plane cuts each into two pieces,
    # more than the clipped-piece overflow starts with. Under it, 200 triangles over the whole frame: more tile
    # entries than the first guess. The frame is sized by neither in advance, and still right the first time.
    x = np.linspace(-3.0, 3.0, 3001)
    floor_positions = np.concatenate([np.stack([x[:-1], np.full(3000, -1.0), np.full(3000, 5.0)], axis=1),
                                      np.stack([x[:-1], np.full(3000, -1.0), np.full(3000, -5.0)], axis=1),
                                      np.stack([x[1:], np.full(3000, -1.0), np.full(3000, -5.0)], axis=1)])
    strips = np.arange(3000)
    floor = make_mesh("floor", floor_positions, np.stack([strips, strips + 6000, strips + 3000], axis=1),
                      material=Material(kd=(0.8, 0.7, 0.6)))
    depths = np.linspace(-2.0, -0.5, 200)
    big_positions = np.concatenate([[[-60.0, -40.0, z], [60.0, -40.0, z], [0.0, 60.0, z]] for z in depths])
    walls = make_mesh("walls", big_positions, np.arange(600).reshape(200, 3), material=Material(kd=(0.3, 0.4, 0.9)))
    scene = scene_of([walls, floor], THREE_LIGHTS, width=256, height=192)
    renderer = Renderer(scene, device=device)
    start = (renderer.buffers.overflow_capacity, renderer.buffers.tile_list_capacity)
    first = renderer.render()
    assert renderer.buffers.overflow_capacity > start[0] and renderer.buffers.tile_list_capacity > start[1]
    np.testing.assert_array_equal(first, renderer.render())
    assert_matches_reference(renderer)
