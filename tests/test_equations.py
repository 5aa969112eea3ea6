"""Pixels computed by hand from the contract's equations, for one quad facing the camera and one light of
each type. The quad lies in z = 0, the camera at z = 3 looks at it, so a pixel centre's surface point is known."""
import math

import numpy as np
import pytest

from clshade import Renderer
from clshade.scene import Light, Material
from tests.scenes import quad_mesh, scene_of

SIZE, FOV, EYE_Z = 33, 60.0, 3.0
MATERIAL = Material(ka=(0.1, 0.2, 0.3), kd=(0.5, 0.4, 0.3), ks=(0.4, 0.3, 0.2), shininess=8.0, blinn_shininess=20.0)


def surface_point(i: int, j: int) -> np.ndarray:
    """Where pixel (column i, row j)'s centre ray meets z = 0."""
    half = math.tan(math.radians(FOV) / 2.0) * EYE_Z
    return np.array([((i + 0.5) / SIZE * 2.0 - 1.0) * half, (1.0 - (j + 0.5) / SIZE * 2.0) * half, 0.0])


def by_hand(p: np.ndarray, light: Light, model: str) -> np.ndarray:
    n = np.array([0.0, 0.0, 1.0])
    v = (np.array([0.0, 0.0, EYE_Z]) - p) / np.linalg.norm(np.array([0.0, 0.0, EYE_Z]) - p)
    if light.type == "ambient":
        return np.multiply(MATERIAL.ka, light.color)
    if light.type == "directional":
        l, att = np.asarray(light.direction) / np.linalg.norm(light.direction), 1.0
    else:
        d = np.linalg.norm(np.asarray(light.position) - p)
        l = (np.asarray(light.position) - p) / d
        a, b, c = light.attenuation
        att = 1.0 / (a + b * d + c * d * d)
    ln = l @ n
    if ln <= 0:
        return np.zeros(3)
    if model == "phong":
        spec = max((2 * ln * n - l) @ v, 0.0) ** MATERIAL.shininess
    else:
        h = (l + v) / np.linalg.norm(l + v)
        spec = max(n @ h, 0.0) ** MATERIAL.blinn_shininess
    return att * (np.multiply(MATERIAL.kd, light.diffuse) * ln + np.multiply(MATERIAL.ks, light.specular) * spec)


LIGHTS = {
    "ambient": Light("ambient", color=(0.6, 0.5, 0.4)),
    "directional": Light("directional", direction=(0.3, -0.2, 1.0), diffuse=(0.6, 0.7, 0.8),
                         specular=(0.5, 0.6, 0.7)),
    "point": Light("point", position=(0.5, 0.4, 1.5), diffuse=(0.9, 0.8, 0.7), specular=(0.7, 0.8, 0.9),
                   attenuation=(1.0, 0.3, 0.2)),
}
PIXELS = [(16, 16), (3, 5), (29, 10), (8, 27), (20, 20)]


@pytest.mark.parametrize("model", ["phong", "blinn-phong"])
@pytest.mark.parametrize("light", sorted(LIGHTS))
def test_phong_shading_matches_hand_computed_pixels(device, light, model):
    # the quad is larger than the view, so every pixel sees it
    scene = scene_of([quad_mesh(size=4.0, material=MATERIAL)], [LIGHTS[light]], width=SIZE, height=SIZE,
                     fov_y=FOV, eye=(0.0, 0.0, EYE_Z), method="phong", model=model)
    image = Renderer(scene, device=device).render()
    for i, j in PIXELS:
        expected = np.clip(by_hand(surface_point(i, j), LIGHTS[light], model), 0, 1)
        np.testing.assert_allclose(image[j, i], expected, atol=2e-5, err_msg=f"pixel ({i}, {j})")


def test_flat_shading_lights_each_triangle_at_its_centroid(device):
    light = LIGHTS["point"]
    mesh = quad_mesh(size=4.0, material=MATERIAL)
    scene = scene_of([mesh], [light], width=SIZE, height=SIZE, fov_y=FOV, method="flat")
    image = Renderer(scene, device=device).render()
    for face, (i, j) in zip(mesh.faces, [(30, 20), (3, 12)]):   # pixels below / above the diagonal
        centroid = mesh.positions[face].mean(axis=0)
        np.testing.assert_allclose(image[j, i], np.clip(by_hand(centroid, light, "phong"), 0, 1), atol=2e-5)


def test_gouraud_interpolates_clamped_vertex_colours(device):
    light = LIGHTS["point"]
    mesh = quad_mesh(size=0.5, material=MATERIAL)
    scene = scene_of([mesh], [light], width=SIZE, height=SIZE, fov_y=FOV, method="gouraud")
    image = Renderer(scene, device=device).render()
    corners = [np.clip(by_hand(p, light, "phong"), 0, 1) for p in mesh.positions]
    # the image centre lies on the diagonal v0-v2, halfway: all vertices share w, so the blend is linear
    np.testing.assert_allclose(image[16, 16], (corners[0] + corners[2]) / 2.0, atol=2e-5)


def test_uncovered_pixels_are_the_background(device):
    scene = scene_of([quad_mesh(size=0.2)], [LIGHTS["ambient"]], background=(0.25, 0.5, 0.75))
    image = Renderer(scene, device=device).render()
    np.testing.assert_array_equal(image[0, 0], np.float32([0.25, 0.5, 0.75]))
    assert not np.allclose(image[16, 16], [0.25, 0.5, 0.75])


def test_sum_is_clamped_to_one(device):
    bright = Light("directional", direction=(0, 0, 1), diffuse=(50.0, 50.0, 50.0), specular=(0.0, 0.0, 0.0))
    scene = scene_of([quad_mesh(size=4.0)], [bright])
    assert Renderer(scene, device=device).render().max() == 1.0


def test_uint8_output_is_the_png_rounding_of_the_float_image(device):
    from clshade.images import to_uint8
    scene = scene_of([quad_mesh(size=4.0, material=MATERIAL)], [LIGHTS["point"], LIGHTS["ambient"]])
    renderer = Renderer(scene, device=device)
    np.testing.assert_array_equal(renderer.render(dtype=np.uint8), to_uint8(renderer.render()))
