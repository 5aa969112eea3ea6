"""Watertight rasterization, tested on the coverage counts: shared edges and vertices cover each pixel centre
exactly once, and the kernels' coverage equals the reference rasterizer's pixel for pixel (piglit/dEQP style:
a diff against a reference rasterizer with a printed seed)."""
import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from clshade import Renderer
from clshade.device import ComputeDevice
from clshade.meshes import make_mesh
from clshade.procedural import grid_faces, uv_sphere
from clshade.reference import coverage_reference, rasterize_reference
from tests.extremes import near_an_edge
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


_COMPUTE: dict = {}


def compute_device(info):
    """One ComputeDevice per device for all the small scenes here: the programs are built once, not once per
    Renderer (which took most of a small frame's time)."""
    if info.index not in _COMPUTE:
        _COMPUTE[info.index] = ComputeDevice(info)
    return _COMPUTE[info.index]


def counts(scene, device):
    return Renderer(scene, device=compute_device(device)).coverage_counts()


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
    # The reference's coverage, but on the silhouette: there a pixel centre can lie closer to an edge than float32's
    # rounding of a vertex (the kernels transform in float32, the reference in float64), and a vertex that lands
    # on half a grid unit snaps either way (seed 161, 35 points: a centre 0.0013 px from an edge, at one pixel).
    # Inside the silhouette every edge is shared by two front faces that snap its vertices alike.
    # A few such pixels, not a shifted silhouette: those flip a large share of the band along it.
    reference = coverage_reference(scene)
    band = near_an_edge(reference, 1)
    differ = np.argwhere((coverage != reference) & ~band)
    assert len(differ) == 0, f"coverage differs from the reference inside the silhouette at {differ.tolist()}"
    assert np.count_nonzero(coverage != reference) <= 0.02 * np.count_nonzero(band), "the silhouette moved"


def test_a_floor_crossing_the_near_plane_stays_watertight(device):
    # the clipped polygons' fans and the near-plane crossings share their edges exactly
    floor = jittered_grid(9, 9, 0.3, 7)
    floor = make_mesh("floor", floor.positions[:, [0, 2, 1]] * [3.0, 1.0, 6.0] + [0.0, -0.5, 0.0], floor.faces)
    scene = scene_of([floor], width=48, height=40, eye=(0.0, 0.0, 3.0), near=0.5, fov_y=80.0)
    coverage = counts(scene, device)
    assert coverage.max() == 1 and (coverage[-1] == 1).all()
    np.testing.assert_array_equal(coverage, coverage_reference(scene))


# ---------------------------------------------------------------------------------------------------------------
# Meshes on the half-pixel grid: their vertices project exactly onto pixel centres and pixel corners, so many edges
# and vertices pass exactly through pixel centres and the top-left rule decides them. The camera is scene_of's
# (eye at z = 3 looking down -z); each vertex is put on the view ray through its screen position, in float64, at a
# chosen view depth w, and snaps to exactly that position on the 1/256-pixel grid (checked on the reference's
# matrices below; the float32 kernels' error, some 1e-5 px, is far under the half grid unit that rounding
# allows).

EYE_Z = 3.0
GRID_FOV = 60.0
CLIPPED_NEAR = 0.25   # the clipped variant's near plane



def on_view_rays(screen: np.ndarray, w: np.ndarray, width: int, height: int) -> np.ndarray:
    """World points at view depth w (> 0 in front of the eye, < 0 behind it) on the rays through screen positions
    (x right, y down, in pixels): the inverse of the projection for scene_of's camera. Behind the eye such a point
    lies on the ray's backward extension, which projects onto the same position."""
    f = 1.0 / np.tan(np.radians(GRID_FOV) / 2.0)
    ndc_x = 2.0 * screen[:, 0] / width - 1.0
    ndc_y = 1.0 - 2.0 * screen[:, 1] / height
    return np.stack([ndc_x * w * (width / height) / f, ndc_y * w / f, EYE_Z - w], axis=1)


def projected(points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Screen positions of world points by the reference's own camera matrices, float64."""
    from clshade.reference import look_at, perspective
    matrix = perspective(GRID_FOV, width / height, 0.1, 100.0) @ look_at((0.0, 0.0, EYE_Z), (0, 0, 0), (0, 1, 0))
    clip = np.concatenate([points, np.ones((len(points), 1))], axis=1) @ matrix.T
    return np.stack([(clip[:, 0] / clip[:, 3] + 1.0) * 0.5 * width,
                     (1.0 - clip[:, 1] / clip[:, 3]) * 0.5 * height], axis=1)


def _front_area2(p: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Twice the signed screen area per face of screen points p (y down), positive for a front face (counter-
    clockwise as seen, as the reference's _signed_area2 counts it)."""
    a, b, c = (p[faces[:, k]] for k in range(3))
    return -((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1]))


def _allowed_near(value: float, allowed) -> float:
    """The half-pixel position nearest `value` that `allowed` accepts."""
    start = round(value * 2.0) / 2.0
    for step in range(64):
        for candidate in (start + step / 2.0, start - step / 2.0):
            if allowed(candidate):
                return candidate
    raise AssertionError(f"no allowed position near {value}")


class LatticeTiling:
    """A tiling of the box [x0, x1] x [y0, y1] (pixels, y down) by a rows x cols grid of nodes on the half-pixel
    grid, interior nodes moved by random half-pixel steps and each cell split along a random diagonal; every
    triangle front-facing on screen. screen: (V, 2) float64, exact multiples of 1/2; faces: (F, 3); ring: the
    boundary nodes in order around the box (clockwise on screen, y down)."""

    def __init__(self, rng, rows: int, cols: int, box, jitter: float, boundary_x=None, boundary_y=None):
        x0, x1, y0, y1 = box
        half = lambda value: True   # noqa: E731 - any half-pixel position
        along_x = [_allowed_near(v, boundary_x or half) for v in np.linspace(x0, x1, cols)]
        along_y = [_allowed_near(v, boundary_y or half) for v in np.linspace(y0, y1, rows)]
        along_x[0], along_x[-1], along_y[0], along_y[-1] = x0, x1, y0, y1
        assert np.all(np.diff(along_x) >= 1.0) and np.all(np.diff(along_y) >= 1.0), (along_x, along_y)
        x, y = np.meshgrid(np.array(along_x), np.array(along_y))
        inner = np.zeros_like(x, dtype=bool)
        inner[1:-1, 1:-1] = True
        step_x, step_y = (x1 - x0) / (cols - 1), (y1 - y0) / (rows - 1)
        dx = inner * rng.uniform(-jitter, jitter, x.shape) * step_x
        dy = inner * rng.uniform(-jitter, jitter, y.shape) * step_y
        diagonal = rng.integers(0, 2, (rows - 1) * (cols - 1)).astype(bool)
        r, c = np.meshgrid(np.arange(rows - 1), np.arange(cols - 1), indexing="ij")
        a, b = (r * cols + c).ravel(), (r * cols + c + 1).ravel()
        d, e = a + cols, b + cols
        faces = np.concatenate([np.where(diagonal[:, None], np.stack([a, d, e], 1), np.stack([a, d, b], 1)),
                                np.where(diagonal[:, None], np.stack([a, e, b], 1), np.stack([b, d, e], 1))])
        # a moved node can fold a triangle over its neighbour (an overlap, not a tiling): halve the moves until
        # every triangle keeps its orientation; the area test is exact on the half-pixel grid
        while True:
            screen = np.stack([(x + np.round(dx * 2.0) / 2.0).ravel(), (y + np.round(dy * 2.0) / 2.0).ravel()], 1)
            area = _front_area2(screen, faces)
            if np.all(area > 0) or np.all(area < 0):
                break
            dx, dy = dx / 2.0, dy / 2.0
        self.screen = screen
        self.faces = faces if area[0] > 0 else faces[:, ::-1].copy()
        top, bottom = list(range(cols)), list(range((rows - 1) * cols, rows * cols))[::-1]
        right = [k * cols + cols - 1 for k in range(1, rows - 1)]
        left = [k * cols for k in range(rows - 2, 0, -1)]
        self.ring = top + right + bottom + left

    def exact_hits(self, width: int, height: int) -> int:
        """How many (pixel centre, triangle edge) pairs of the frame have the centre exactly on the edge, vertices
        included: the cases the top-left rule decides."""
        doubled = np.round(self.screen * 2.0).astype(np.int64)   # pixel centres are the odd points here
        edges = np.unique(np.sort(np.concatenate([self.faces[:, [0, 1]], self.faces[:, [1, 2]],
                                                  self.faces[:, [2, 0]]]), axis=1), axis=0)
        hits = 0
        for i, j in edges:
            (ax, ay), (bx, by) = doubled[i], doubled[j]
            xs = np.arange(max(min(ax, bx), 0), min(max(ax, bx), 2 * width) + 1)
            ys = np.arange(max(min(ay, by), 0), min(max(ay, by), 2 * height) + 1)
            px, py = np.meshgrid(xs[xs % 2 == 1], ys[ys % 2 == 1])
            hits += int(((bx - ax) * (py - ay) - (by - ay) * (px - ax) == 0).sum())
        return hits


def _box_mask(box, width: int, height: int) -> np.ndarray:
    """The pixels whose centres a tiling of the box covers: its left and top sides are in, by the top-left
    rule, its right and bottom sides out."""
    x0, x1, y0, y1 = box
    centres_x, centres_y = np.arange(width) + 0.5, np.arange(height) + 0.5
    return (((centres_y >= y0) & (centres_y < y1))[:, None] & ((centres_x >= x0) & (centres_x < x1))[None, :])


def half_pixel_grid_mesh(seed: int, width: int, height: int, rows: int, cols: int, variant: str, box=None):
    """A random lattice tiling as a mesh, with the pixels it covers (H, W) and its count of exact edge hits.

    variant: "planar" (every vertex on the z = 0 plane); "depths" (each vertex at its own view depth, 1.8 to 4.2,
    on the same screen position); "clipped": "depths" plus an outer fan from the box's boundary to one vertex
    behind the eye, whose triangles the near plane clips, so that the mesh covers the whole frame. The box's
    boundary nodes and the fan's apex then sit where no on-screen pixel centre lies within 1/512 px of the line
    through the apex and a boundary node (the clipped edges' snapped ends are computed differently by the float32
    kernels and the float64 reference; away from pixel centres that cannot change a pixel).
    box: the clipped variant's (x0, x1, y0, y1) in whole pixels, x0 and x1 of one parity, y0 and y1 too;
    random when None."""
    rng = np.random.default_rng(seed)
    if variant == "clipped":
        # The apex at a pixel corner near the centre, every boundary node at a pixel corner, top and bottom ones at
        # even x offsets from the apex, left and right ones (corners included) at odd y offsets. The line from the
        # apex through a node at offset (p, q), reduced to lowest terms (p', q'), misses every pixel centre by at
        # least 1/(2 |(p', q')|) px unless p' and q' are both odd, which these offsets rule out.
        if box is None:
            x0 = _near_tile_border(rng, -8, int(0.14 * width))
            x1 = _near_tile_border(rng, int(0.86 * width), width + 8, parity=x0 % 2)
            y0 = _near_tile_border(rng, -8, int(0.14 * height))
            y1 = _near_tile_border(rng, int(0.86 * height), height + 8, parity=y0 % 2)
            apex = np.array([width // 2 + int(rng.integers(-3, 4)), height // 2 + int(rng.integers(-3, 4))])
        else:
            x0, x1, y0, y1 = box
            assert (x1 - x0) % 2 == 0 and (y1 - y0) % 2 == 0, box
            apex = np.array([(x0 + x1) // 2, (y0 + y1) // 2])
        apex += [int(apex[0] - x0) % 2, int(apex[1] - y0 + 1) % 2]
        box = (float(x0), float(x1), float(y0), float(y1))
        boundary_x = lambda v: v == int(v) and (int(v) - apex[0]) % 2 == 0   # noqa: E731
        boundary_y = lambda v: v == int(v) and (int(v) - apex[1]) % 2 == 1   # noqa: E731
    else:
        # anywhere on the half-pixel grid, sides often next to a tile border, possibly past the frame's edges
        x0 = _near_tile_border(rng, -12, width // 2, half=True)
        y0 = _near_tile_border(rng, -12, height // 2, half=True)
        box = (x0, _near_tile_border(rng, int(x0) + width // 3, width + 12, half=True),
               y0, _near_tile_border(rng, int(y0) + height // 3, height + 12, half=True))
        boundary_x = boundary_y = None
    tiling = LatticeTiling(rng, rows, cols, box, float(rng.uniform(0.0, 0.45)), boundary_x, boundary_y)
    screen, faces = tiling.screen, tiling.faces
    w = np.full(len(screen), EYE_Z) if variant == "planar" else rng.uniform(1.8, 4.2, len(screen))
    positions = on_view_rays(screen, w, width, height)
    if variant == "clipped":
        # the apex behind the eye, on the backward extension of the ray through the apex's pixel corner
        positions = np.concatenate([positions, on_view_rays(apex[None, :].astype(np.float64), np.array([-3.0]),
                                                            width, height)])
        ring, v = tiling.ring, len(screen)
        fan = np.array([[ring[k], ring[(k + 1) % len(ring)], v] for k in range(len(ring))])
        # the clipped wedge's polygon on screen is a, b, then both far out beyond b and a (3x from the apex):
        # orient each fan triangle so that it is a front face like the box's
        far = lambda p: apex + 3.0 * (p - apex)   # noqa: E731
        for row in fan:
            a, b = screen[row[0]], screen[row[1]]
            quad = np.array([a, b, far(b), far(a)])
            shoelace = sum(quad[k, 0] * quad[(k + 1) % 4, 1] - quad[(k + 1) % 4, 0] * quad[k, 1] for k in range(4))
            if -shoelace < 0:
                row[[0, 1]] = row[[1, 0]]
        faces = np.concatenate([faces, fan])
        mask = np.ones((height, width), dtype=bool)
        _check_rays_miss_pixel_centres(screen[ring], apex.astype(np.float64), width, height)
        # where the near plane cuts the wedges (view depth CLIPPED_NEAR on the way from w to -3 behind the eye):
        # beyond the frame, each wedge's two cut points past the same side of it, so the cut edge crosses no pixel
        k = w[ring] / CLIPPED_NEAR * (CLIPPED_NEAR + 3.0) / (w[ring] + 3.0)
        cut = apex + k[:, None] * (screen[ring] - apex)
        beyond = np.stack([cut[:, 0] < -1, cut[:, 0] > width + 1, cut[:, 1] < -1, cut[:, 1] > height + 1], 1)
        assert (beyond & np.roll(beyond, -1, axis=0)).any(axis=1).all(), cut
    else:
        mask = _box_mask(box, width, height)
    # the vertices land exactly where they were put (on the reference's matrices; the apex is clipped away)
    snapped = projected(positions[:len(screen)], width, height) * 256.0
    assert np.abs(snapped - screen * 256.0).max() < 1e-6
    return positions, faces, mask, tiling.exact_hits(width, height)


def _near_tile_border(rng, low: int, high: int, *, half: bool = False, parity=None) -> float:
    """A position in [low, high] for a side of a tiled box: most often within a pixel of a tile border (where an
    off-by-one in a tile's range would show), on the pixel grid (or the half-pixel grid with half=True), of the
    given parity where one is given."""
    step = 0.5 if half else 1.0
    candidates = np.arange(low, high + step, step)
    if parity is not None:
        candidates = candidates[candidates % 2 == parity]
    border = candidates[np.abs((candidates + 16) % 32 - 16) <= 1.0]
    pool = border if len(border) and rng.uniform() < 0.7 else candidates
    return float(pool[rng.integers(0, len(pool))])


def _check_rays_miss_pixel_centres(nodes: np.ndarray, apex: np.ndarray, width: int, height: int) -> None:
    """Every pixel centre of the frame beyond a boundary node, on the ray from the apex, lies at least 1/512 px
    off that ray's line (see half_pixel_grid_mesh)."""
    px, py = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    for node in nodes:
        d = node - apex
        beyond = (px - node[0]) * d[0] + (py - node[1]) * d[1] >= 0
        distance = np.abs(d[0] * (py - node[1]) - d[1] * (px - node[0])) / np.hypot(*d)
        assert not beyond.any() or distance[beyond].min() >= 1.0 / 512.0, (node, apex)


def check_half_pixel_grid_mesh(device, seed, width, height, cells, variant, flip, box=None):
    """The checks of test_half_pixel_grid_meshes_are_watertight_and_match_the_reference on one mesh."""
    print(f"seed {seed} size {width}x{height} cells {cells} variant {variant} flip {flip:.2f} box {box}")
    positions, faces, mask, hits = half_pixel_grid_mesh(seed, width, height, cells[0], cells[1], variant, box)
    print(f"{hits} pixel centres exactly on an edge or vertex")
    flipped = np.random.default_rng(seed + 1).uniform(size=len(faces)) < flip     # both windings in one mesh
    faces = np.where(flipped[:, None], faces[:, ::-1], faces)
    near = CLIPPED_NEAR if variant == "clipped" else 0.1
    scenes = [scene_of([make_mesh("lattice", positions, f)], width=width, height=height, near=near)
              for f in (faces, faces[:, ::-1])]

    coverage, ids = _coverage_and_ids(scenes[0], device, cull="none")
    np.testing.assert_array_equal(coverage, mask.astype(np.int32), err_msg=f"seed {seed}")
    np.testing.assert_array_equal(coverage, coverage_reference(scenes[0]), err_msg=f"seed {seed}")
    np.testing.assert_array_equal(ids, rasterize_reference(scenes[0]).triangle, err_msg=f"seed {seed}")

    # cull "back": each winding's front faces, drawn on their own, and the other winding's fill the region
    backs = []
    for scene in scenes:
        culled = scene.with_options(cull="back")
        coverage, ids = _coverage_and_ids(culled, device)
        np.testing.assert_array_equal(coverage, coverage_reference(culled), err_msg=f"seed {seed}")
        np.testing.assert_array_equal(ids, rasterize_reference(culled).triangle, err_msg=f"seed {seed}")
        backs.append(coverage)
    np.testing.assert_array_equal(backs[0] + backs[1], mask.astype(np.int32), err_msg=f"seed {seed}")


def _coverage_and_ids(scene, device, **options):
    renderer = Renderer(scene, device=compute_device(device))
    return renderer.coverage_counts(**options), renderer.triangle_ids(**options)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 2 ** 31 - 1), size=st.tuples(st.integers(35, 65), st.integers(35, 65)),
       cells=st.tuples(st.integers(3, 9), st.integers(3, 9)), variant=st.sampled_from(["planar", "depths", "clipped"]),
       flip=st.floats(0.0, 1.0))
def test_half_pixel_grid_meshes_are_watertight_and_match_the_reference(device, seed, size, cells, variant, flip):
    """A tiling whose edges and vertices pass exactly through many pixel centres: coverage exactly 1 on the tiled
    region and 0 elsewhere with cull "none"; with cull "back" the front faces and the back faces of each winding
    again add up to the region; the coverage counts equal the reference's pixel for pixel, and so do the final
    triangle ids (the frame with the depth test and the depth-based skipping of listed triangles; a tiling has
    no depth ties)."""
    check_half_pixel_grid_mesh(device, seed, 2 * size[0], 2 * size[1], cells, variant, flip)


@pytest.mark.parametrize("box", [(33, 95, 33, 95), (31, 97, 31, 97), (1, 127, 1, 127), (65, 127, 65, 127),
                                 (1, 63, 1, 63)])
def test_a_clipped_half_pixel_grid_mesh_with_sides_next_to_tile_borders(device, box):
    """The clipped variant in a 128 x 128 frame with the box's sides a pixel either side of tile borders (or of
    the frame's edges): the near plane's wedges around it span more than 2 x 2 tiles, so they are binned by
    testing each tile against their edges, and some cover a single column or row of a tile, so a tile's range
    off by one there (or in the raster stage) leaves a hole."""
    check_half_pixel_grid_mesh(device, 11, 128, 128, (6, 5), "clipped", 0.3, box)


@pytest.mark.parametrize("behind, cull", [("back faces", "none"), ("clipped front face", "back")])
def test_a_layer_hidden_behind_a_tiling_is_skipped_without_holes(device, behind, cull):
    """A front-facing tiling in front covers whole tiles (a 128 x 128 frame of 4 x 4 tiles, the box spanning
    more than the middle 2 x 2), and a larger layer lies behind it: the raster stage draws each tile's front faces
    first, then skips every later-listed triangle that lies behind the farthest depth they left. The later ones
    here are the hidden layer's: back faces of a tiling with cull "none", or the pieces of one front-facing
    triangle clipped at the guard band with cull "back". Its ids must show wherever the front tiling does not
    cover, and nowhere else, exactly as the reference's: no hole from the skipping, nothing hidden shown."""
    size = 128
    rng = np.random.default_rng(5)
    front = LatticeTiling(rng, 8, 7, (8.5, 119.0, 6.0, 121.5), 0.4)
    front_positions = on_view_rays(front.screen, rng.uniform(2.4, 3.0, len(front.screen)), size, size)
    if behind == "back faces":
        layer = LatticeTiling(rng, 6, 6, (-6.0, 134.0, -4.5, 133.0), 0.4)
        layer_positions = on_view_rays(layer.screen, rng.uniform(4.0, 5.0, len(layer.screen)), size, size)
        layer_faces = layer.faces[:, ::-1]                    # clockwise on screen
    else:
        # far past the guard band (2^20 px) on every side, so the near half of the frame's tiles list its pieces
        corners = np.array([[size / 2, -4e6], [4e6, 4e6], [-4e6, 4e6]])
        layer_positions = on_view_rays(corners, np.full(3, 4.5), size, size)
        layer_faces = np.array([[0, 1, 2]]) if _front_area2(corners, np.array([[0, 1, 2]]))[0] > 0 \
            else np.array([[0, 2, 1]])
    scene = scene_of([make_mesh("front", front_positions, front.faces),
                      make_mesh("hidden", layer_positions, layer_faces)], width=size, height=size, cull=cull)
    ids = Renderer(scene, device=compute_device(device)).triangle_ids()
    reference = rasterize_reference(scene).triangle
    np.testing.assert_array_equal(ids, reference)
    covered = _box_mask((8.5, 119.0, 6.0, 121.5), size, size)
    n_front = len(front.faces)
    assert (ids[covered] < n_front).all() and (ids[covered] >= 0).all()
    assert (ids[~covered] >= n_front).all()
