"""Where the float64 reference renderer puts triangles and which pixels it gives them: its camera matrices
against GLU's, the image's orientation, the top-left fill rule (shared edges through pixel centres covered once),
huge and degenerate triangles, near- and far-plane clipping (a clipped grid still covers each pixel once),
back-face culling, and the depth test with its tie rule."""
from __future__ import annotations

import numpy as np
import pytest

from clshade.reference import coverage_reference, look_at, perspective, rasterize_reference, render_reference
from clshade.scene import Camera, Light, Material
from tests.reference_scenes import BIG, make_mesh, make_scene, pixel_to_world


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
