"""What the float64 reference renderer interpolates across a triangle: Phong shading's position and Gouraud
shading's colours perspective-correctly on a tilted triangle, zero vertex normals falling back to the face
normal, an unnormalized interpolated normal kept short without renormalize, and a model matrix and a scene far
from the origin giving the image of the scene at the origin."""
from __future__ import annotations

import numpy as np

from clshade.reference import rasterize_reference, render_reference
from clshade.scene import Camera, Light, Material
from tests.reference_scenes import BIG, MATERIAL, make_mesh, make_scene, pixel_world_points


TILT_CAMERA = Camera(eye=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0), fov_y=60.0, near=0.5, far=50.0)
TILTED = [(-3.0, -3.0, -2.0), (3.0, -2.0, -8.0), (0.0, 4.0, -5.0)]


def _ray_hits(size: int) -> np.ndarray:
    """Where each pixel centre's ray from the origin meets the plane of TILTED: (H, W, 3)."""
    t = np.tan(np.radians(30.0))
    x, y = pixel_world_points(size)                    # NDC of the pixel centres
    d = np.stack([x * t, y * t, -np.ones_like(x)], axis=-1)
    p0, p1, p2 = (np.array(p) for p in TILTED)
    n = np.cross(p1 - p0, p2 - p0)
    return d * ((n @ p0) / (d @ n))[..., None]


def _world_barycentrics(p: np.ndarray) -> np.ndarray:
    p0, p1, p2 = (np.array(q) for q in TILTED)
    e1, e2 = p1 - p0, p2 - p0
    m = np.linalg.pinv(np.stack([e1, e2], axis=1))     # (2, 3): exact for points in the plane
    b12 = (p - p0) @ m.T
    return np.concatenate([1.0 - b12.sum(axis=-1, keepdims=True), b12], axis=-1)


def test_phong_interpolates_position_perspective_correctly():
    size = 32
    q = np.array([1.0, 2.0, -1.0])
    light = Light(type="point", position=tuple(q), diffuse=(1.0, 1.0, 1.0), specular=(1.0, 1.0, 1.0),
                  attenuation=(0.5, 0.1, 0.02))
    mesh = make_mesh(TILTED, [[0, 1, 2]], material=MATERIAL)
    scene = make_scene([mesh], [light], size=size, camera=TILT_CAMERA)
    vis = rasterize_reference(scene)
    image = render_reference(scene, method="phong")
    covered = vis.triangle == 0
    assert covered.sum() > 100

    p = _ray_hits(size)[covered]
    np.testing.assert_allclose(np.einsum("nk,kc->nc", vis.barycentrics[covered], np.array(TILTED)), p,
                               rtol=0, atol=1e-3)
    n = mesh.face_normals[0]
    d = np.linalg.norm(q - p, axis=-1)
    l = (q - p) / d[:, None]
    v = -p / np.linalg.norm(p, axis=-1, keepdims=True)
    l_dot_n = l @ n
    r = 2.0 * l_dot_n[:, None] * n - l
    spec = np.where(l_dot_n > 0, np.maximum(np.sum(r * v, axis=-1), 0.0) ** 8.0, 0.0)
    att = 1.0 / (0.5 + 0.1 * d + 0.02 * d * d)
    expected = att[:, None] * (np.array(MATERIAL.kd) * np.maximum(l_dot_n, 0.0)[:, None]
                               + np.array(MATERIAL.ks) * spec[:, None])
    np.testing.assert_allclose(image[covered], np.clip(expected, 0.0, 1.0), rtol=0, atol=2e-3)


def test_gouraud_interpolates_colours_perspective_correctly():
    size = 32
    normals = [(0.0, 0.0, 1.0), (0.6, 0.0, 0.8), (0.0, 0.6, 0.8)]
    light = Light(type="directional", direction=(0.3, 0.4, 1.0), diffuse=(1.0, 1.0, 1.0))
    material = Material(ka=(0.0, 0.0, 0.0), kd=(0.9, 0.5, 0.2), ks=(0.0, 0.0, 0.0))
    scene = make_scene([make_mesh(TILTED, [[0, 1, 2]], vertex_normals=normals, material=material)], [light],
                       size=size, camera=TILT_CAMERA, method="gouraud")
    image = render_reference(scene)
    covered = rasterize_reference(scene).triangle == 0
    l = np.array([0.3, 0.4, 1.0]) / np.linalg.norm([0.3, 0.4, 1.0])
    corner = np.array([np.clip(np.array(material.kd) * max(l @ np.array(n), 0.0), 0, 1) for n in normals])
    expected = _world_barycentrics(_ray_hits(size)[covered]) @ corner
    np.testing.assert_allclose(image[covered], expected, rtol=0, atol=1e-3)


def test_zero_vertex_normals_fall_back_to_face_normal():
    light = Light(type="directional", direction=(0.0, 1.0, 1.0), diffuse=(1.0, 1.0, 1.0))
    material = Material(ka=(0.0, 0.0, 0.0), kd=(1.0, 1.0, 1.0), ks=(0.0, 0.0, 0.0))
    zero = np.zeros((3, 3))
    scene = make_scene([make_mesh(BIG, [[0, 1, 2]], vertex_normals=zero, material=material)], [light], size=4)
    for method in ("flat", "gouraud", "phong"):
        for renormalize in (True, False):
            image = render_reference(scene, method=method, renormalize=renormalize)
            np.testing.assert_allclose(image, np.sqrt(0.5), rtol=0, atol=1e-12)


def test_unnormalized_interpolated_normal_without_renormalize():
    """Opposite-ish vertex normals shorten the interpolated normal: renormalize=False keeps it short."""
    normals = [(0.6, 0.0, 0.8), (-0.6, 0.0, 0.8), (0.0, 0.0, 1.0)]
    light = Light(type="directional", direction=(0.0, 0.0, 1.0), diffuse=(1.0, 1.0, 1.0))
    material = Material(ka=(0.0, 0.0, 0.0), kd=(1.0, 1.0, 1.0), ks=(0.0, 0.0, 0.0))
    tri = [(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (0.0, 3.0, 0.0)]
    scene = make_scene([make_mesh(tri, [[0, 1, 2]], vertex_normals=normals, material=material)], [light],
                       size=8, method="phong")
    vis = rasterize_reference(scene)
    covered = vis.triangle == 0
    b = vis.barycentrics[covered]
    n = b @ np.array(normals)
    np.testing.assert_allclose(render_reference(scene, renormalize=False)[covered][:, 0], n[:, 2], atol=1e-12)
    np.testing.assert_allclose(render_reference(scene, renormalize=True)[covered][:, 0],
                               n[:, 2] / np.linalg.norm(n, axis=-1), atol=1e-12)


def test_model_matrix_and_far_from_origin_scene_match_the_scene_at_the_origin():
    offset = np.array([1e5, -2e5, 3e5])
    matrix = np.eye(4)
    matrix[:3, :3] = [[0.0, -2.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 2.0]]   # rotate 90 about z, scale 2
    local = [(-2.0, 2.0, 0.0), (-2.0, -2.0, 0.0), (2.0, 0.0, 0.0)]        # BIG rotated back, halved
    lights = [Light(type="point", position=(0.3, 0.2, 0.6), attenuation=(1.0, 0.2, 0.1)),
              Light(type="directional", direction=(1.0, 0.0, 1.0)), Light(type="ambient", color=(0.2,) * 3)]
    at_origin = make_scene([make_mesh(BIG, [[0, 1, 2]], material=MATERIAL)], lights, size=12)
    reference = render_reference(at_origin)

    moved = matrix.copy()
    moved[:3, 3] = offset
    far_lights = [Light(type="point", position=tuple(offset + (0.3, 0.2, 0.6)), attenuation=(1.0, 0.2, 0.1)),
                  lights[1], lights[2]]
    camera = Camera(eye=tuple(offset + (0.0, 0.0, 1.0)), target=tuple(offset), fov_y=90.0)
    far = make_scene([make_mesh(local, [[0, 1, 2]], material=MATERIAL, matrix=moved)], far_lights, size=12,
                     camera=camera)
    for method in ("flat", "gouraud", "phong"):
        np.testing.assert_allclose(render_reference(far, method=method),
                                   render_reference(at_origin, method=method), rtol=0, atol=1e-9)
    assert reference.max() > 0.2
