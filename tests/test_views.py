"""Many views of one scene in one call: Renderer.render_many and iter_views draw each camera exactly as update()
then render() do, bit for bit, also where a view outgrows the buffers the one before it sized; and
clshade.orbit's cameras are evenly spaced about the target."""
from __future__ import annotations

import itertools
from dataclasses import replace

import numpy as np
import pytest

import clshade
from clshade import Camera, Renderer, orbit
from clshade.errors import SceneError, UsageError
from clshade.outputs import OUTPUTS
from scenes import THREE_LIGHTS, quad_mesh, scene_of, torus_scene
from test_cameras import opencv_twin


def one_by_one(renderer: Renderer, cameras, **options):
    views = []
    for camera in cameras:
        renderer.update(camera=camera)
        views.append(renderer.render(**options))
    return views


@pytest.mark.parametrize("ahead", [0, 1, 3])
@pytest.mark.parametrize("options", [dict(method="phong"), dict(method="gouraud", dtype=np.uint8),
                                     dict(method="flat", outputs=OUTPUTS), dict(outputs=("depth", "mask"))])
def test_render_many_is_update_then_render_for_each_view(device, options, ahead):
    """Whether the views are enqueued one at a time (CPU devices) or ahead of their collection (others)."""
    scene = torus_scene(64)
    cameras = orbit(scene.camera, 5)
    renderer = Renderer(scene, device=device)
    renderer.views_ahead = ahead
    many = renderer.render_many(cameras, **options)
    assert renderer.scene.camera == scene.camera   # its own camera afterwards
    singles = one_by_one(Renderer(scene, device=device), cameras, **options)
    if "outputs" in options:
        assert list(many) == list(singles[0])
        for name in many:
            assert many[name].shape == (5, *singles[0][name].shape)
            for index, single in enumerate(singles):
                assert np.array_equal(many[name][index], single[name]), (name, index)
    else:
        assert many.shape == (5, 64, 64, 3) and many.dtype == options.get("dtype", np.float32)
        for index, single in enumerate(singles):
            assert np.array_equal(many[index], single), index
    assert not np.array_equal(singles[0] if "outputs" not in options else singles[0][next(iter(many))],
                              singles[2] if "outputs" not in options else singles[2][next(iter(many))])


def stack_scene() -> tuple:
    """Twenty quads one behind the other: seen from afar they cover a few tiles; from close by each covers every
    tile, twenty times the tile entries the first view sized the lists for."""
    quads = [quad_mesh(-0.01 * k, 1.0) for k in range(20)]
    scene = scene_of(quads, THREE_LIGHTS, width=256, height=256, eye=(0.0, 0.0, 40.0))
    return scene, [scene.camera, replace(scene.camera, eye=(0.0, 0.0, 0.5)), replace(scene.camera, eye=(0.3, 0.2, 0.6))]


@pytest.mark.parametrize("ahead", [0, 1])
def test_a_view_that_outgrows_the_buffers_is_drawn_whole(device, ahead):
    scene, cameras = stack_scene()
    renderer = Renderer(scene, device=device)
    renderer.views_ahead = ahead
    renderer.render()
    generation = renderer.buffers.generation
    many = renderer.render_many(cameras, outputs=("color", "triangle_id"))
    assert renderer.buffers.generation > generation   # the lists grew during the views
    singles = one_by_one(Renderer(scene, device=device), cameras, outputs=("color", "triangle_id"))
    for index, single in enumerate(singles):
        assert np.array_equal(many["color"][index], single["color"])
        assert np.array_equal(many["triangle_id"][index], single["triangle_id"])
    assert (many["triangle_id"][1] >= 0).all()


def test_iter_views_holds_one_view_at_a_time(device):
    """An endless stream of cameras: iter_views draws as they are asked for, never the whole stream."""
    scene = torus_scene(32)
    endless = itertools.cycle(orbit(scene.camera, 7))
    renderer = Renderer(scene, device=device)
    views = renderer.iter_views(endless, outputs="depth")
    first = [next(views)["depth"] for _ in range(9)]
    views.close()
    assert renderer.scene.camera == scene.camera
    assert np.array_equal(first[0], first[7]) and np.array_equal(first[1], first[8])
    assert np.array_equal(first[0], renderer.render(outputs="depth")["depth"])


def test_no_cameras_give_no_views(device):
    renderer = Renderer(torus_scene(16), device=device)
    assert renderer.render_many([]).shape == (0, 16, 16, 3)
    frame = renderer.render_many([], outputs=("depth", "mask"))
    assert frame["depth"].shape == (0, 16, 16) and frame["mask"].dtype == bool


def test_a_bad_camera_names_its_key_after_the_views_before_it(device):
    scene = torus_scene(16)
    bad = replace(scene.camera, near=-1.0)
    renderer = Renderer(scene, device=device)
    views = renderer.iter_views([scene.camera, bad])
    with pytest.raises(SceneError, match="camera.near"):
        list(views)
    assert renderer.scene.camera == scene.camera
    with pytest.raises(SceneError, match="camera.near"):
        renderer.render_many([scene.camera, bad])


def test_orbit_spaces_the_cameras_evenly_about_the_target():
    camera = Camera(eye=(1.0, 2.0, 3.0), target=(0.5, -0.5, 0.0), up=(0.0, 1.0, 0.0), fov_y=40.0)
    views = orbit(camera, 8)
    assert len(views) == 8 and views[0] is camera
    target, up = np.asarray(camera.target), np.asarray(camera.up)
    offsets = [np.asarray(view.eye) - target for view in views]
    for offset, view in zip(offsets, views):
        assert np.isclose(np.linalg.norm(offset), np.linalg.norm(offsets[0]), rtol=1e-12)
        assert np.isclose(offset @ up, offsets[0] @ up, rtol=1e-12)   # the elevation
        assert replace(view, eye=camera.eye) == camera                 # nothing else changes
    flat = [offset - (offset @ up) * up for offset in offsets]
    for a, b in zip(flat, flat[1:] + flat[:1]):
        angle = np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b)))
        assert np.isclose(angle, 45.0, atol=1e-9)
        assert np.cross(a, b) @ up > 0   # one way round


def test_an_opencv_camera_orbits_as_a_rigid_body():
    """About its own up through its target (Camera derives both: an OpenCV camera has no world up), as a fov
    camera with that eye, target and up orbits."""
    fov = torus_scene(64).camera
    camera = opencv_twin(fov, 64, 64)
    views, fov_views = orbit(camera, 6), orbit(replace(fov, target=camera.target, up=camera.up), 6)
    for view, fov_view in zip(views[1:], fov_views[1:]):
        assert view.intrinsics == camera.intrinsics and (view.near, view.far) == (camera.near, camera.far)
        rotation = np.asarray(view.world_to_camera)[:3, :3]
        assert np.abs(rotation @ rotation.T - np.eye(3)).max() < 1e-12
        assert np.allclose(view.eye, fov_view.eye, atol=1e-9)
        clshade.scenefile.validate_camera("orbit", view)


@pytest.mark.parametrize("n", [0, -1, 2.5, True])
def test_orbit_needs_a_whole_number_of_views(n):
    with pytest.raises(UsageError, match="orbit: n"):
        orbit(torus_scene(16).camera, n)
