"""The float64 reference renderer's lighting against hand-computed pixels: directional and point lights under
Phong and Blinn-Phong, flat and Gouraud shading on a plane facing the camera, lights behind or on the surface,
alpha = 0, ambient light clamped, no lights, and the background where nothing is covered. The expected colours
assume the unit camera of tests/reference_scenes.py."""
from __future__ import annotations

import numpy as np

from clshade.reference import rasterize_reference, render_reference
from clshade.scene import Light, Material
from tests.reference_scenes import BIG, MATERIAL, make_mesh, make_scene, pixel_world_points


def test_directional_light_phong_matches_hand_computation():
    size = 16
    light = Light(type="directional", direction=(1.0, 1.0, 1.0), diffuse=(0.8, 0.7, 0.6),
                  specular=(1.0, 0.9, 0.5))
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]], material=MATERIAL)], [light], size=size)
    image = render_reference(scene, method="phong", model="phong")

    x, y = pixel_world_points(size)
    s3 = np.sqrt(3.0)
    l_dot_n = 1.0 / s3                                    # n = (0, 0, 1), l = (1, 1, 1) / sqrt 3
    r = np.array([-1.0, -1.0, 1.0]) / s3                  # 2 (l.n) n - l
    v_len = np.sqrt(x * x + y * y + 1.0)                  # v = (eye - p) / |eye - p| = (-x, -y, 1) / len
    r_dot_v = (-x * r[0] - y * r[1] + r[2]) / v_len
    expected = (np.array(MATERIAL.kd) * l_dot_n * np.array(light.diffuse)
                + np.array(MATERIAL.ks) * (np.maximum(r_dot_v, 0.0) ** 8.0)[..., None] * np.array(light.specular))
    np.testing.assert_allclose(image, np.clip(expected, 0.0, 1.0), rtol=0, atol=1e-12)


def test_directional_light_blinn_phong_matches_hand_computation():
    size = 16
    light = Light(type="directional", direction=(0.0, -2.0, 2.0), diffuse=(0.5, 0.5, 0.5),
                  specular=(1.0, 1.0, 1.0))
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]], material=MATERIAL)], [light], size=size)
    image = render_reference(scene, method="phong", model="blinn-phong")

    x, y = pixel_world_points(size)
    l = np.array([0.0, -1.0, 1.0]) / np.sqrt(2.0)
    v = np.stack([-x, -y, np.ones_like(x)], axis=-1) / np.sqrt(x * x + y * y + 1.0)[..., None]
    h = l + v
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    expected = (np.array(MATERIAL.kd) * l[2] * 0.5
                + np.array(MATERIAL.ks) * (np.maximum(h[..., 2], 0.0) ** 20.0)[..., None])
    np.testing.assert_allclose(image, np.clip(expected, 0.0, 1.0), rtol=0, atol=1e-12)


def test_flat_and_gouraud_on_a_plane_facing_the_camera():
    """Flat: one colour, lit at the centroid. Gouraud: vertex colours (clamped) interpolated; the plane is at
    constant depth, so perspective-correct interpolation is plain screen-space interpolation here."""
    size = 16
    light = Light(type="directional", direction=(1.0, 1.0, 1.0), diffuse=(0.8, 0.7, 0.6),
                  specular=(1.0, 0.9, 0.5))
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]], material=MATERIAL)], [light], size=size)

    def hand_colour(p):
        p = np.asarray(p, dtype=np.float64)
        n = np.array([0.0, 0.0, 1.0])
        l = np.ones(3) / np.sqrt(3.0)
        v = (np.array([0.0, 0.0, 1.0]) - p) / np.linalg.norm(np.array([0.0, 0.0, 1.0]) - p)
        r = 2.0 * (l @ n) * n - l
        c = (np.array(MATERIAL.kd) * (l @ n) * np.array(light.diffuse)
             + np.array(MATERIAL.ks) * max(r @ v, 0.0) ** 8.0 * np.array(light.specular))
        return np.clip(c, 0.0, 1.0)

    flat = render_reference(scene, method="flat")
    centroid = np.mean(np.array(BIG), axis=0)
    np.testing.assert_allclose(flat, np.broadcast_to(hand_colour(centroid), flat.shape), rtol=0, atol=1e-12)

    gouraud = render_reference(scene, method="gouraud")
    x, y = pixel_world_points(size)
    (ax, ay, _), (bx, by, _), (cx, cy, _) = BIG
    det = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
    b1 = ((x - ax) * (cy - ay) - (cx - ax) * (y - ay)) / det
    b2 = ((bx - ax) * (y - ay) - (x - ax) * (by - ay)) / det
    b0 = 1.0 - b1 - b2
    corners = [hand_colour(p) for p in BIG]
    expected = b0[..., None] * corners[0] + b1[..., None] * corners[1] + b2[..., None] * corners[2]
    np.testing.assert_allclose(gouraud, expected, rtol=0, atol=1e-12)


def test_point_light_with_attenuation_matches_hand_computation():
    size = 16
    q = np.array([0.3, -0.2, 0.5])
    a, b, c = 1.0, 0.5, 0.25
    light = Light(type="point", position=tuple(q), diffuse=(1.0, 0.9, 0.8), specular=(0.6, 0.6, 0.6),
                  attenuation=(a, b, c))
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]], material=MATERIAL)], [light], size=size)
    image = render_reference(scene, method="phong", model="phong")

    x, y = pixel_world_points(size)
    p = np.stack([x, y, np.zeros_like(x)], axis=-1)
    to_light = q - p
    d = np.linalg.norm(to_light, axis=-1)
    l = to_light / d[..., None]
    att = 1.0 / (a + b * d + c * d * d)
    l_dot_n = l[..., 2]
    r = 2.0 * l_dot_n[..., None] * np.array([0.0, 0.0, 1.0]) - l
    v = (np.array([0.0, 0.0, 1.0]) - p) / np.linalg.norm(np.array([0.0, 0.0, 1.0]) - p, axis=-1)[..., None]
    spec = np.maximum(np.sum(r * v, axis=-1), 0.0) ** 8.0
    expected = att[..., None] * (np.array(MATERIAL.kd) * l_dot_n[..., None] * np.array(light.diffuse)
                                 + np.array(MATERIAL.ks) * spec[..., None] * np.array(light.specular))
    np.testing.assert_allclose(image, np.clip(expected, 0.0, 1.0), rtol=0, atol=1e-12)


def test_light_behind_surface_and_light_on_surface_give_nothing():
    """l.n <= 0: no diffuse and no highlight (even with alpha = 0); d = 0 at a fragment: no contribution."""
    behind = Light(type="directional", direction=(0.0, 0.0, -1.0))
    material = Material(ka=(0.0, 0.0, 0.0), kd=(1.0, 1.0, 1.0), ks=(1.0, 1.0, 1.0), shininess=0.0)
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]], material=material)], [behind], size=4)
    assert np.all(render_reference(scene) == 0.0)
    # Light in the plane exactly at the sample point of pixel (1, 1) of a 4x4 image: (-0.25, 0.25, 0).
    on_surface = Light(type="point", position=(-0.25, 0.25, 0.0), diffuse=(1.0, 1.0, 1.0))
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]], material=material)], [on_surface], size=4)
    image = render_reference(scene)
    assert np.all(np.isfinite(image))
    assert np.all(image[1, 1] == 0.0)


def test_alpha_zero_gives_power_one_where_lit():
    light = Light(type="directional", direction=(0.0, 1.0, 1.0), diffuse=(0.0, 0.0, 0.0),
                  specular=(0.5, 0.5, 0.5))
    material = Material(ka=(0.0, 0.0, 0.0), kd=(0.0, 0.0, 0.0), ks=(0.4, 0.6, 0.8), shininess=0.0,
                        blinn_shininess=0.0)
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]], material=material)], [light], size=8)
    for model in ("phong", "blinn-phong"):
        image = render_reference(scene, model=model)
        np.testing.assert_allclose(image, np.broadcast_to([0.2, 0.3, 0.4], image.shape), rtol=0, atol=1e-15)


def test_ambient_only_is_clamped_and_background_is_exact():
    size = 16
    material = Material(ka=(0.5, 2.0, 0.25), kd=(1.0, 1.0, 1.0), ks=(1.0, 1.0, 1.0))
    ambient = Light(type="ambient", color=(0.4, 0.8, 2.0))
    # A triangle filling the lower-left half of the image (below the diagonal through pixel corners).
    tri = [(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (-1.0, 1.0, 0.0)]
    background = (0.25, 0.5, 0.75)
    scene = make_scene([make_mesh(tri, [[0, 1, 2]], material=material)], [ambient], size=size,
                       background=background)
    for method in ("flat", "gouraud", "phong"):
        image = render_reference(scene, method=method)
        vis = rasterize_reference(scene)
        covered = vis.triangle >= 0
        assert covered.sum() > 0 and (~covered).sum() > 0
        np.testing.assert_allclose(image[covered], np.broadcast_to([0.2, 1.0, 0.5], image[covered].shape),
                                   rtol=0, atol=1e-15)
        assert np.all(image[~covered] == np.array(background))
        # Pixel (i, j) samples x + y = 2 (i - j) / size: the hypotenuse x + y = 0 runs through the centres
        # i = j, and it is a right edge (the inside is to its lower left), so those are not covered.
        i, j = np.meshgrid(np.arange(size), np.arange(size), indexing="xy")
        np.testing.assert_array_equal(covered, i < j)


def test_no_lights_is_black_and_nothing_covered_is_background():
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]])], [], size=4)
    assert np.all(render_reference(scene) == 0.0)
    off_screen = [(5.0, 5.0, 0.0), (6.0, 5.0, 0.0), (5.0, 6.0, 0.0)]
    scene = make_scene([make_mesh(off_screen, [[0, 1, 2]])], [Light(type="ambient")], size=4,
                       background=(0.1, 0.2, 0.3))
    image = render_reference(scene)
    assert image.shape == (4, 4, 3) and image.dtype == np.float64
    assert np.all(image == np.array([0.1, 0.2, 0.3]))
