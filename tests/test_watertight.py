"""Watertight rasterization, tested on the coverage counts: shared edges and vertices cover each pixel centre
exactly once, and the kernels' coverage equals the reference rasterizer's pixel for pixel (piglit/dEQP style:
a diff against a reference rasterizer with a printed seed)."""
import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clshade import Renderer
from clshade.meshes import make_mesh
from clshade.procedural import grid_faces, uv_sphere
from clshade.reference import coverage_reference
from tests.scenes import scene_of

# a camera at z = 3 with fov 60 sees |y| < tan(30 deg) * 3 = 1.73 of the z = 0 plane, |x| < 1.73 * aspect
VIEW_HALF = 1.8


def jittered_grid(rows: int, cols: int, jitter: float, seed: int, aspect: float = 1.0):
    """A grid over a little more than the whole view, interior vertices moved at random, so edges cross pixel
    centres at arbitrary slopes; shared vertices keep it a closed tiling."""
    rng = np.random.default_rng(seed)
    half_x, half_y = VIEW_HALF * aspect, VIEW_HALF
    x, y = np.meshgrid(np.linspace(-half_x, half_x, cols), np.linspace(-half_y, half_y, rows))
    inner = np.zeros_like(x, dtype=bool)
    inner[1:-1, 1:-1] = True
    dx = inner * rng.uniform(-jitter, jitter, x.shape) * (2 * half_x / (cols - 1))
    dy = inner * rng.uniform(-jitter, jitter, y.shape) * (2 * half_y / (rows - 1))
    faces = grid_faces(rows, cols, wrap_cols=False, wrap_rows=False)
    # a jittered cell can turn non-convex and fold one of its triangles over its neighbour, which is an
    # overlap, not a tiling: halve the jitter until every triangle keeps its orientation
    while True:
        positions = np.stack([(x + dx).ravel(), (y + dy).ravel(), np.zeros(x.size)], axis=1)
        a, b, c = (positions[faces[:, k], :2] for k in range(3))
        cross = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])
        if np.all(cross < 0) or np.all(cross > 0):
            return make_mesh("grid", positions, faces)
        dx, dy = dx / 2, dy / 2


def counts(scene, device):
    return Renderer(scene, device=device).coverage_counts()


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_full_screen_grid_covers_every_pixel_exactly_once(device, seed):
    print(f"seed {seed}")
    scene = scene_of([jittered_grid(13, 11, 0.4, seed, aspect=61 / 47)], width=61, height=47)
    coverage = counts(scene, device)
    assert coverage.min() == 1 and coverage.max() == 1, f"seed {seed}"


@pytest.mark.parametrize("cull, per_pixel", [("back", 1), ("none", 2)])
def test_a_closed_convex_mesh_covers_each_pixel_once_per_side(device, cull, per_pixel):
    sphere = make_mesh("sphere", *uv_sphere(9, 17))
    scene = scene_of([sphere], width=57, height=43, cull=cull)
    coverage = counts(scene, device)
    assert set(np.unique(coverage)) == {0, per_pixel}
    np.testing.assert_array_equal(coverage, coverage_reference(scene))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2 ** 31 - 1), rows=st.integers(3, 12), cols=st.integers(3, 12),
       jitter=st.floats(0.0, 0.49), size=st.tuples(st.integers(8, 48), st.integers(8, 48)))
def test_random_grids_are_watertight_and_match_the_reference(device, seed, rows, cols, jitter, size):
    print(f"seed {seed}")
    grid = jittered_grid(rows, cols, jitter, seed, aspect=size[0] / size[1])
    scene = scene_of([grid], width=size[0], height=size[1])
    coverage = counts(scene, device)
    assert coverage.min() == 1 and coverage.max() == 1
    np.testing.assert_array_equal(coverage, coverage_reference(scene))


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2 ** 31 - 1), n_points=st.integers(8, 60))
def test_random_convex_hulls_cover_once_with_culling(device, seed, n_points):
    print(f"seed {seed}")
    rng = np.random.default_rng(seed)
    hull = trimesh.convex.convex_hull(rng.normal(size=(n_points, 3)) * [1.0, 0.8, 0.6])
    mesh = make_mesh("hull", hull.vertices, hull.faces)
    scene = scene_of([mesh], width=40, height=32, eye=(0.3, 0.4, 4.0), cull="back")
    coverage = counts(scene, device)
    assert coverage.max() == 1
    np.testing.assert_array_equal(coverage, coverage_reference(scene))


def test_a_floor_crossing_the_near_plane_stays_watertight(device):
    # the clipped polygons' fans and the near-plane crossings share their edges exactly
    floor = jittered_grid(9, 9, 0.3, 7)
    floor = make_mesh("floor", floor.positions[:, [0, 2, 1]] * [3.0, 1.0, 6.0] + [0.0, -0.5, 0.0], floor.faces)
    scene = scene_of([floor], width=48, height=40, eye=(0.0, 0.0, 3.0), near=0.5, fov_y=80.0)
    coverage = counts(scene, device)
    assert coverage.max() == 1 and (coverage[-1] == 1).all()
    np.testing.assert_array_equal(coverage, coverage_reference(scene))
