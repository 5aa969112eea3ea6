"""The contract's three camera forms drawn by the kernels on every CPU device: the OpenCV pinhole's pixel
convention, its equivalence with a fov camera (also after --size), and orthographic cameras, each held to the
float64 reference as the perspective camera is."""
from __future__ import annotations

import numpy as np
import pytest

from clshade import Camera, Renderer
from clshade.transforms import look_at_rotation
from matching import assert_matches_reference
from scenes import THREE_LIGHTS, quad_mesh, scene_of, torus_meshes, torus_scene
from dataclasses import replace


def opencv_twin(camera: Camera, width: int, height: int) -> Camera:
    """The OpenCV camera the contract says a fov camera is: f = (H / 2) / tan(fov_y / 2), c = size / 2 - 0.5,
    R the look-at's with y and z turned, t = -R eye."""
    f = (height / 2) / np.tan(np.radians(camera.fov_y) / 2)
    rotation = look_at_rotation(camera)[:3, :3] * [[1.0], [-1.0], [-1.0]]
    world_to_camera = np.eye(4)
    world_to_camera[:3, :3] = rotation
    world_to_camera[:3, 3] = -rotation @ np.asarray(camera.eye)
    return Camera.from_opencv([[f, 0, width / 2 - 0.5], [0, f, height / 2 - 0.5], [0, 0, 1]], world_to_camera,
                              near=camera.near, far=camera.far)


def assert_same_image(renderer: Renderer, other: Renderer, **options):
    """The same picture: the same triangle at every pixel but where rounding of the two cameras' float64
    matrices tips a tie (none expected, at most 0.1 %), and colours equal to float32 rounding elsewhere."""
    ids, other_ids = renderer.triangle_ids(**options), other.triangle_ids(**options)
    same = ids == other_ids
    assert (~same).sum() <= 1e-3 * max(int((ids >= 0).sum()), 1)
    difference = np.abs(renderer.render(**options) - other.render(**options))[same]
    assert difference.max() <= 1e-5


@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
def test_opencv_camera_equivalent_to_a_fov_camera_draws_the_same_image(device, method):
    scene = torus_scene(96)
    twin = replace(scene, camera=opencv_twin(scene.camera, 96, 96))
    assert_same_image(Renderer(scene, device=device), Renderer(twin, device=device), method=method)


def test_size_rescales_the_intrinsics_as_a_resize_does(device):
    """The twin of a 64x48 fov camera, resized to 160x120 by the size option, is the twin at 160x120."""
    scene = scene_of(torus_meshes(), THREE_LIGHTS, width=64, height=48, eye=(0.3, 1.8, 2.6), fov_y=50.0)
    twin = replace(scene, camera=opencv_twin(scene.camera, 64, 48)).with_options(size=(160, 120))
    assert_same_image(Renderer(scene.with_options(size=(160, 120)), device=device), Renderer(twin, device=device))


def test_opencv_pixel_centres_see_the_points_that_project_to_them(device):
    """A tilted camera over a floor: the world point drawn at pixel (row v, column u), projected by
    u' = fx Xc.x / Xc.z + cx, v' = fy Xc.y / Xc.z + cy, lands on (u, v) itself, OpenCV's pixel centre (a
    half-pixel slip would miss by 0.5)."""
    fx, fy, cx, cy = 70.0, 64.0, 30.2, 21.7
    base = scene_of([quad_mesh(0.0, 3.0)], THREE_LIGHTS, width=64, height=48)
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, -0.8, -0.6], [0.0, 0.6, -0.8]])   # z forward, tilted down
    world_to_camera = np.eye(4)
    world_to_camera[:3, :3] = rotation
    world_to_camera[:3, 3] = -rotation @ np.array([0.2, -0.9, 2.5])
    camera = Camera.from_opencv([fx, fy, cx, cy], world_to_camera, near=0.1, far=50.0)
    frame = Renderer(replace(base, camera=camera), device=device).render(outputs=("position", "mask"))
    v, u = np.nonzero(frame["mask"])
    assert len(u) > 500
    xc = frame["position"][v, u].astype(np.float64) @ rotation.T + world_to_camera[:3, 3]
    assert np.abs(fx * xc[:, 0] / xc[:, 2] + cx - u).max() < 0.02
    assert np.abs(fy * xc[:, 1] / xc[:, 2] + cy - v).max() < 0.02


def ortho_scene(**shading):
    camera = Camera(eye=(0.3, 1.8, 2.6), target=(0.0, 0.0, 0.0), projection="orthographic", ortho_height=2.4,
                    fov_y=45.0, near=0.5, far=10.0)
    return replace(torus_scene(96, **shading), camera=camera)


@pytest.mark.parametrize("model", ["phong", "blinn-phong"])
@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
def test_orthographic_camera_matches_the_reference(device, method, model):
    assert_matches_reference(Renderer(ortho_scene(), device=device), method=method, model=model)


@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
def test_opencv_camera_matches_the_reference(device, method):
    scene = torus_scene(80)
    camera = opencv_twin(replace(scene.camera, eye=(1.2, 1.1, 2.2)), 80, 80)
    skewed = replace(camera, intrinsics=(88.0, 80.0, 35.0, 44.5))   # off-centre and anisotropic
    assert_matches_reference(Renderer(replace(scene, camera=skewed), device=device), method=method)


def test_orthographic_light_sees_one_view_vector(device):
    """A plane facing an orthographic camera under a directional light: the same l, n and v at every pixel, so
    one colour, highlight and all, and the same depth; under a perspective camera the highlight moves."""
    floor = quad_mesh(-1.0, 2.0)
    light = THREE_LIGHTS[2]
    ortho = scene_of([floor], (light,), width=40, height=30, eye=(0.0, 0.0, 3.0))
    ortho = replace(ortho, camera=replace(ortho.camera, projection="orthographic", ortho_height=1.0))
    frame = Renderer(ortho, device=device).render(outputs=("color", "depth", "mask"))
    assert frame["mask"].all()
    assert (frame["color"] == frame["color"][0, 0]).all()
    assert np.abs(frame["depth"] - 4.0).max() <= 4e-6
    perspective = Renderer(scene_of([floor], (light,), width=40, height=30, eye=(0.0, 0.0, 3.0)), device=device)
    assert len(np.unique(perspective.render().reshape(-1, 3), axis=0)) > 10
