"""The float64 reference renderer against hand-computed pixels and the raster rules.

Most scenes use the "unit camera": eye (0, 0, 1) looking at the origin, fov_y 90, a square image, so a
world point (x, y, 0) lands exactly at NDC (x, y) and pixel (i, j) samples the world point
(2 (i + 0.5) / W - 1, 1 - 2 (j + 0.5) / H, 0). Expected colours are computed here from the spec's equations.
"""
from __future__ import annotations

import numpy as np
import pytest

from clshade.reference import coverage_reference, look_at, perspective, rasterize_reference, render_reference
from clshade.scene import Camera, Light, Material, Mesh, Output, Scene, Shading


# ------------------------------------------------------------------------------------------------ helpers

def make_mesh(positions, faces, vertex_normals=None, material=Material(), matrix=None, name="m") -> Mesh:
    """A Mesh with face normals normalize((p1 - p0) x (p2 - p0)) and, unless given, area-weighted vertex
    normals (the spec's "vertex" normals, without welding)."""
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    p0, p1, p2 = (positions[faces[:, k]] for k in range(3))
    cross = np.cross(p1 - p0, p2 - p0)
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    face_normals = np.divide(cross, length, out=np.zeros_like(cross), where=length > 0)
    if vertex_normals is None:
        summed = np.zeros_like(positions)
        for k in range(3):
            np.add.at(summed, faces[:, k], cross)
        length = np.linalg.norm(summed, axis=1, keepdims=True)
        vertex_normals = np.divide(summed, length, out=np.zeros_like(summed), where=length > 0)
    return Mesh(name=name, positions=positions, faces=faces,
                vertex_normals=np.asarray(vertex_normals, dtype=np.float64), face_normals=face_normals,
                matrix=np.eye(4) if matrix is None else np.asarray(matrix, dtype=np.float64), material=material)


UNIT_CAMERA = Camera(eye=(0.0, 0.0, 1.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), fov_y=90.0,
                     near=0.1, far=100.0)


def make_scene(meshes, lights=(), size=16, camera=UNIT_CAMERA, background=(0.0, 0.0, 0.0), **shading):
    width, height = (size, size) if isinstance(size, int) else size
    return Scene(output=Output(width, height, background), camera=camera, meshes=tuple(meshes),
                 lights=tuple(lights), shading=Shading(**shading))


def pixel_world_points(size: int) -> tuple[np.ndarray, np.ndarray]:
    """World points (x, y) on the plane z = 0 that the unit camera's pixel centres see, each (H, W)."""
    centres = (np.arange(size) + 0.5) / size * 2.0
    x = centres[None, :] - 1.0
    y = 1.0 - centres[:, None]
    return np.broadcast_to(x, (size, size)), np.broadcast_to(y, (size, size))


def pixel_to_world(px: float, py: float, size: int) -> tuple[float, float, float]:
    """A point given in pixel units (y down) as the world point on z = 0 the unit camera maps there."""
    return (2.0 * px / size - 1.0, 1.0 - 2.0 * py / size, 0.0)


# Big triangle in z = 0, counter-clockwise seen from +z (front-facing), covering all of NDC [-1, 1]^2.
BIG = [(-4.0, -4.0, 0.0), (4.0, -4.0, 0.0), (0.0, 4.0, 0.0)]
MATERIAL = Material(ka=(0.1, 0.2, 0.3), kd=(0.5, 0.4, 0.3), ks=(0.3, 0.25, 0.2), shininess=8.0,
                    blinn_shininess=20.0)


# ------------------------------------------------------------------------------------------------ camera

def test_camera_matrices_follow_glu():
    view = look_at((1.0, 2.0, 3.0), (1.0, 2.0, -1.0), (0.0, 1.0, 0.0))
    np.testing.assert_allclose(view @ [1.0, 2.0, 3.0, 1.0], [0.0, 0.0, 0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(view @ [2.0, 3.0, -1.0, 1.0], [1.0, 1.0, -4.0, 1.0], atol=1e-15)
    view = look_at((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))     # looking down +x, z up
    np.testing.assert_allclose(view @ [5.0, 0.0, 1.0, 1.0], [0.0, 1.0, -5.0, 1.0], atol=1e-15)
    proj = perspective(90.0, 2.0, 1.0, 10.0)
    for z_eye, z_ndc in ((-1.0, -1.0), (-10.0, 1.0)):
        clip = proj @ [-z_eye, -z_eye, z_eye, 1.0]      # x = y = distance: 45 degrees right and up
        np.testing.assert_allclose(clip[:3] / clip[3], [0.5, 1.0, z_ndc], atol=1e-15)


# ------------------------------------------------------------------------------------------------ lighting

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


# ------------------------------------------------------------------------------------------------ raster rules

def test_image_orientation_upper_left():
    size = 16
    tri = [(-0.9, 0.9, 0.0), (-0.9, 0.1, 0.0), (-0.1, 0.9, 0.0)]    # NDC x < 0, y > 0
    counts = coverage_reference(make_scene([make_mesh(tri, [[0, 1, 2]])], size=size))
    rows, cols = np.nonzero(counts)
    assert len(rows) > 10
    assert rows.max() < size // 2 and cols.max() < size // 2
    assert counts[1, 1] == 1                                         # near the top-left corner
    # A 32x8 image: aspect 4, so world x in [-0.9, -0.1] is NDC x in [-0.225, -0.025], columns 12..15.
    counts = coverage_reference(make_scene([make_mesh(tri, [[0, 1, 2]])], size=(32, 8)))
    rows, cols = np.nonzero(counts)
    assert rows.max() < 4 and cols.min() >= 12 and cols.max() < 16 and counts[0, 12] == 1


@pytest.mark.parametrize("flip", [False, True])
def test_top_left_rule_on_square_with_diagonal_through_centres(flip):
    size = 8
    corners = [pixel_to_world(px + 0.5, py + 0.5, size) for px, py in [(1, 1), (6, 1), (6, 6), (1, 6)]]
    faces = [[0, 1, 2], [0, 2, 3]] if not flip else [[0, 2, 1], [0, 3, 2]]
    counts = coverage_reference(make_scene([make_mesh(corners, faces)], size=size))
    expected = np.zeros((size, size), dtype=np.int64)
    expected[1:6, 1:6] = 1      # left edge and top edge inclusive, right and bottom exclusive
    np.testing.assert_array_equal(counts, expected)


def test_top_left_rule_on_fan_around_a_pixel_centre():
    size = 10
    ring = [(1, 1), (5, 1), (9, 1), (9, 5), (9, 9), (5, 9), (1, 9), (1, 5)]
    positions = [pixel_to_world(5.5, 5.5, size)] + [pixel_to_world(px + 0.5, py + 0.5, size) for px, py in ring]
    faces = [[0, 1 + k, 1 + (k + 1) % 8] for k in range(8)]
    counts = coverage_reference(make_scene([make_mesh(positions, faces)], size=size))
    expected = np.zeros((size, size), dtype=np.int64)
    expected[1:9, 1:9] = 1
    np.testing.assert_array_equal(counts, expected)


def test_top_left_rule_on_random_grid_covers_every_pixel_once():
    seed = int(np.random.SeedSequence().entropy % (2 ** 32))
    print(f"random seed {seed}")
    rng = np.random.default_rng(seed)
    size, n = 24, 6
    # A grid of vertices beyond the image, interior vertices jittered onto the half-pixel grid so that many
    # edges run exactly through pixel centres and corners.
    g = np.linspace(-2.0, size + 2.0, n)
    while True:   # redraw until no triangle is folded over (the test is about the fill rule, not folds)
        px, py = np.meshgrid(g, g, indexing="xy")
        jitter = rng.integers(-3, 4, size=(2, n, n)) * 0.5
        jitter[:, [0, -1], :] = 0.0
        jitter[:, :, [0, -1]] = 0.0
        px, py = np.round(px + jitter[0]) + 0.5 * rng.integers(0, 2, (n, n)), np.round(py + jitter[1])
        positions = [pixel_to_world(x, y, size) for x, y in zip(px.ravel(), py.ravel())]
        faces = []
        for r in range(n - 1):
            for c in range(n - 1):
                a, b, d, e = r * n + c, r * n + c + 1, (r + 1) * n + c, (r + 1) * n + c + 1
                faces += [[a, d, b], [b, d, e]] if rng.random() < 0.5 else [[a, d, e], [a, e, b]]
        p = np.array(positions)[np.array(faces)]
        if np.all(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])[:, 2] > 0):
            break
    counts = coverage_reference(make_scene([make_mesh(positions, faces)], size=size))
    np.testing.assert_array_equal(counts, np.ones((size, size), dtype=np.int64), err_msg=f"seed {seed}")


def test_huge_triangles_cover_the_screen_exactly_once():
    """Vertices 1e7 screens away (guard-band clipping keeps integer edge functions exact)."""
    size = 16
    big = 1e7
    positions = [(-big, -big, 0.0), (big, -big, 0.0), (big, big, 0.0), (-big, big, 0.0)]
    counts = coverage_reference(make_scene([make_mesh(positions, [[0, 1, 2], [0, 2, 3]])], size=size))
    np.testing.assert_array_equal(counts, np.ones((size, size), dtype=np.int64))
    # An odd size: the shared diagonal now runs through pixel centres.
    counts = coverage_reference(make_scene([make_mesh(positions, [[0, 1, 2], [0, 2, 3]])], size=size + 1))
    np.testing.assert_array_equal(counts, np.ones((size + 1, size + 1), dtype=np.int64))


def test_degenerate_triangles_cover_nothing():
    line = [(-0.5, -0.5, 0.0), (0.0, 0.0, 0.0), (0.5, 0.5, 0.0)]
    point = [(0.1, 0.1, 0.0)] * 3
    tiny = [(0.0, 0.0, 0.0), (1e-9, 0.0, 0.0), (0.0, 1e-9, 0.0)]    # zero area after snapping
    for tri in (line, point, tiny):
        assert coverage_reference(make_scene([make_mesh(tri, [[0, 1, 2]])], size=16)).sum() == 0


# ------------------------------------------------------------------------------------------------ clipping

FLOOR_CAMERA = Camera(eye=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0), up=(0.0, 1.0, 0.0), fov_y=90.0,
                      near=2.0, far=100.0)


@pytest.mark.parametrize("near_z", [-0.5, 5.0])   # a vertex between eye and near, or behind the eye
def test_near_plane_clips_a_crossing_triangle(near_z):
    """A floor y = -1 seen from the origin: pixel row j sees the floor at distance -1 / y_ndc, which is nearer
    than near = 2 for y_ndc < -0.5 (rows 24..31 of 32): those rows are empty, rows 16..23 are floor."""
    size = 32
    floor = [(-50.0, -1.0, near_z), (50.0, -1.0, near_z), (0.0, -1.0, -60.0)]   # front-facing from above
    scene = make_scene([make_mesh(floor, [[0, 1, 2]])], [Light(type="ambient")], size=size,
                       camera=FLOOR_CAMERA)
    for cull in ("none", "back"):
        counts = coverage_reference(make_scene(scene.meshes, size=size, camera=FLOOR_CAMERA, cull=cull))
        assert np.all(counts[:16] == 0)                # above the horizon
        assert np.all(counts[16:24, 8:24] == 1)        # clipped, not dropped
        assert np.all(counts[24:] == 0)                # nothing nearer than near
    vis = rasterize_reference(scene)
    depth = vis.depth[vis.triangle >= 0]
    assert depth.min() >= 0.0 and depth.max() <= 1.0
    # Window depth of a covered pixel: the floor point's eye z is 1 / y_ndc.
    j = 20
    y_ndc = 1.0 - 2.0 * (j + 0.5) / size
    z_eye = 1.0 / y_ndc
    z_clip = (102.0 / -98.0) * z_eye + (2.0 * 100.0 * 2.0) / -98.0       # gluPerspective's third row
    z_ndc = z_clip / -z_eye
    # Vertex snapping (<= 1/512 px) moves the depth plane a little: the floor's depth changes 0.13 per row.
    np.testing.assert_allclose(vis.depth[j, 16], (z_ndc + 1.0) / 2.0, rtol=0, atol=1e-3)
    # Reversed winding: back-facing from above, culled (orientation from the clipped polygon).
    reversed_floor = make_mesh(floor, [[0, 2, 1]])
    assert coverage_reference(make_scene([reversed_floor], size=size, camera=FLOOR_CAMERA, cull="back")).sum() == 0
    assert coverage_reference(make_scene([reversed_floor], size=size, camera=FLOOR_CAMERA)).sum() > 0


def test_clipped_grid_covers_every_pixel_once():
    """A jittered floor grid crossing the near plane (rows of vertices behind the eye, between the eye and near,
    and beyond): triangles clipped on both sides of a shared edge still cover each pixel exactly once."""
    seed = int(np.random.SeedSequence().entropy % (2 ** 32))
    print(f"random seed {seed}")
    rng = np.random.default_rng(seed)
    size = 32
    xs = np.linspace(-300.0, 300.0, 7)
    zs = np.array([6.0, 1.0, -0.7, -1.5, -2.5, -4.0, -8.0, -20.0, -60.0, -99.0])
    x, z = np.meshgrid(xs, zs, indexing="xy")
    x = x + rng.uniform(-20.0, 20.0, x.shape)
    z[1:-1] += rng.uniform(-0.2, 0.2, z[1:-1].shape)
    nx = len(xs)
    positions = [(a, -1.0, b) for a, b in zip(x.ravel(), z.ravel())]
    faces = []
    for r in range(len(zs) - 1):
        for c in range(nx - 1):
            a, b, d, e = r * nx + c, r * nx + c + 1, (r + 1) * nx + c, (r + 1) * nx + c + 1
            faces += [[a, b, e], [a, e, d]] if rng.random() < 0.5 else [[a, b, d], [b, e, d]]
    mesh = make_mesh(positions, faces)
    assert np.all(mesh.face_normals[:, 1] > 0.99)                  # all front-facing from above
    for cull in ("none", "back"):
        counts = coverage_reference(make_scene([mesh], size=size, camera=FLOOR_CAMERA, cull=cull))
        expected = np.zeros((size, size), dtype=np.int64)
        expected[16:24] = 1      # below the horizon (row 16 sees the floor 32 away) and beyond near (rows < 24)
        np.testing.assert_array_equal(counts, expected, err_msg=f"seed {seed}")


def test_triangles_nearer_than_near_or_beyond_far_are_not_drawn():
    camera = Camera(eye=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0), fov_y=90.0, near=1.0, far=10.0)
    def at(z):
        return make_mesh([(-4.0 * -z, -4.0 * -z, z), (4.0 * -z, -4.0 * -z, z), (0.0, 4.0 * -z, z)], [[0, 1, 2]])
    assert coverage_reference(make_scene([at(-0.5)], size=8, camera=camera)).sum() == 0
    assert coverage_reference(make_scene([at(-11.0)], size=8, camera=camera)).sum() == 0
    assert coverage_reference(make_scene([at(-5.0)], size=8, camera=camera)).sum() == 64
    # A floor crossing the far plane: the far part is missing, the near part drawn.
    floor = make_mesh([(-30.0, -1.0, -2.0), (30.0, -1.0, -2.0), (0.0, -1.0, -40.0)], [[0, 1, 2]])
    counts = coverage_reference(make_scene([floor], size=32, camera=camera))
    # Floor seen at distance -1 / y_ndc: beyond far = 10 for y_ndc > -0.1, i.e. rows 16 and 17 of 32.
    assert np.all(counts[16:18, 14:18] == 0) and np.all(counts[18:24, 14:18] == 1)


def test_flat_shading_of_a_clipped_triangle_uses_its_own_centroid():
    size = 16
    floor = [(-50.0, -1.0, -0.5), (50.0, -1.0, -0.5), (0.0, -1.0, -60.0)]
    q = np.array([0.0, 3.0, -10.0])
    material = Material(ka=(0.0, 0.0, 0.0), kd=(1.0, 1.0, 1.0), ks=(0.0, 0.0, 0.0))
    light = Light(type="point", position=tuple(q), diffuse=(20.0, 20.0, 20.0), attenuation=(0.0, 0.0, 1.0))
    scene = make_scene([make_mesh(floor, [[0, 1, 2]], material=material)], [light], size=size,
                       camera=FLOOR_CAMERA, method="flat")
    image = render_reference(scene)
    centroid = np.mean(np.array(floor), axis=0)
    d = np.linalg.norm(q - centroid)
    expected = min(1.0, 20.0 * (q - centroid)[1] / d / (d * d))
    covered = rasterize_reference(scene).triangle >= 0
    assert covered.sum() > 0
    np.testing.assert_allclose(image[covered], expected, rtol=0, atol=1e-12)


# ------------------------------------------------------------------------------------------------ culling, depth

def test_back_face_culling():
    size = 8
    front = make_mesh(BIG, [[0, 1, 2]])
    back = make_mesh(BIG, [[0, 2, 1]])
    assert coverage_reference(make_scene([front], size=size, cull="back")).sum() == size * size
    assert coverage_reference(make_scene([back], size=size, cull="back")).sum() == 0
    assert coverage_reference(make_scene([back], size=size, cull="none")).sum() == size * size


def test_depth_test_nearest_wins_and_lower_index_wins_ties():
    size = 8
    near = make_mesh(BIG, [[0, 1, 2]], name="near")
    far = make_mesh([(x, y, -0.5) for x, y, _ in BIG], [[0, 1, 2]], name="far")
    for meshes, nearest in (((near, far), 0), ((far, near), 1)):
        vis = rasterize_reference(make_scene(meshes, size=size))
        assert np.all(vis.triangle == nearest)
    # Coplanar twins: exact depth ties, the first triangle stays.
    twin = make_mesh(BIG + BIG, [[0, 1, 2], [3, 4, 5]])
    assert np.all(rasterize_reference(make_scene([twin], size=size)).triangle == 0)


# ------------------------------------------------------------------------------------------------ interpolation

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


# ------------------------------------------------------------------------------------------------ crop

def _crop_scenes():
    """A torus and a sphere (a few thousand triangles, a non-square image), and a floor grid that crosses the
    near plane and passes beside and behind the eye (clipped triangles, some wholly behind the eye)."""
    from clshade.meshes import make_mesh as validated_mesh
    from clshade.procedural import plane, torus, uv_sphere
    from tests.scenes import THREE_LIGHTS, scene_of

    ring = validated_mesh("torus", *torus(32, 16), material=MATERIAL)
    ball = validated_mesh("ball", *uv_sphere(12, 24, 0.45), material=Material(kd=(0.2, 0.5, 0.8)))
    objects = scene_of([ring, ball], THREE_LIGHTS, width=64, height=40, eye=(0.3, 1.8, 2.6), fov_y=50.0,
                       background=(0.1, 0.2, 0.3))
    floor = validated_mesh("floor", *plane(20.0, 16, y=-0.3), material=MATERIAL)
    grazing = scene_of([floor], THREE_LIGHTS, width=48, height=36, eye=(0.2, 0.0, 1.0), target=(0.0, -0.1, 0.0),
                       near=0.2, background=(0.3, 0.3, 0.3))
    return {"torus": objects, "grazing": grazing}


@pytest.mark.parametrize("name, crop", [
    ("torus", (20, 8, 17, 13)), ("torus", (46, 24, 18, 16)), ("torus", (0, 0, 64, 40)),
    ("grazing", (0, 14, 20, 15)), ("grazing", (30, 20, 18, 16)), ("grazing", (5, 0, 1, 36))],
    ids=["torus-inside", "torus-bottom-right-corner", "torus-whole", "grazing-left-edge",
         "grazing-bottom-right-corner", "grazing-one-column"])
def test_crop_is_the_slice_of_the_full_image(name, crop):
    scene = _crop_scenes()[name]
    x0, y0, w, h = crop
    window = (slice(y0, y0 + h), slice(x0, x0 + w))
    vis, cropped_vis = rasterize_reference(scene), rasterize_reference(scene, crop=crop)
    np.testing.assert_array_equal(cropped_vis.triangle, vis.triangle[window])
    np.testing.assert_array_equal(cropped_vis.barycentrics, vis.barycentrics[window])
    np.testing.assert_array_equal(cropped_vis.depth, vis.depth[window])
    np.testing.assert_array_equal(coverage_reference(scene, crop=crop), coverage_reference(scene)[window])
    for method in ("flat", "gouraud", "phong"):
        full = render_reference(scene, method=method)
        part = render_reference(scene, method=method, crop=crop)
        assert part.shape == (h, w, 3)
        np.testing.assert_array_equal(part, full[window])          # bit-identical, not just close
    assert (vis.triangle[window] >= 0).any()                       # the crops see some geometry


@pytest.mark.parametrize("crop", [(0, 0, 0, 4), (0, 0, 4, -1), (-1, 0, 4, 4), (60, 0, 5, 4), (0, 38, 4, 3),
                                  (0, 0, 4), (0.0, 0, 4, 4), (True, 0, 4, 4), "0,0,4,4"])
def test_crop_outside_the_image_or_empty_is_refused(crop):
    scene = _crop_scenes()["torus"]            # 64 x 40
    with pytest.raises(ValueError, match="crop"):
        render_reference(scene, crop=crop)
