"""Extremes of rasterization and clipping (docs/robustness.md, the rows from `degenerate-triangles-only` to
`crossing-far`): triangles with no area, seen edge-on, far thinner or smaller than a pixel, or 1e6 to 1e8 px
across (inside and beyond the guard band); and triangles in, on or through the near plane, at the eye, behind
it, and beyond or across the far plane, each for every method x model x build against the reference
(tests/extremes.py), with their coverage counts held to the reference rasterizer's.
"""
from __future__ import annotations

from functools import partial as P

import numpy as np

from clshade.procedural import grid_faces
from clshade.scene import Scene
from tests.extremes import (BACKGROUND, CENTRE, OTHER, SIZE, Case, Check, Frame, assert_close, coverage_as_in,
                            extreme_case_test, extreme_coverage_test, facing, mesh, quad_scene, square)

HUGE_MAX_ABS = {"precise": 2e-2, "fast": 2e-2}   # see the huge-triangle cases

# One scene-space unit at the quads' depth (z = 0, camera at z = 3, fov 60) in pixels of a 33-pixel image.
PX_PER_UNIT = (SIZE / 2.0) / (3.0 * np.tan(np.radians(30.0)))


# -- rasterization

def degenerate_only() -> Scene:
    positions = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [2.0, 2.0, 0.0], [0.5, -0.3, 0.0]]
    return quad_scene([mesh(positions, [[0, 0, 1], [0, 1, 2], [3, 3, 3], [1, 1, 1]])])


def edge_on(with_edge: bool = True) -> Scene:
    # a triangle in the plane y = 0, which holds the eye: on screen it is a line
    back = square(2.0, z=-1.0, material=OTHER)
    edge = mesh([[-1.0, 0.0, 0.5], [1.0, 0.0, 0.5], [0.0, 0.0, -0.5]], [[0, 1, 2]])
    return quad_scene([back, edge] if with_edge else [back])


def slivers() -> Scene:
    # a fan from the square's corner (-1, -1) to 64 + 64 points along its top and right edges, with points
    # crowded toward (1, 1) down to 2^-22 apart: triangles far thinner than the 1/256-pixel grid
    steps = np.concatenate([np.linspace(-1.0, 1.0, 65)[:-1], 1.0 - 2.0 ** -np.arange(7.0, 23.0), [1.0]])
    top = np.stack([steps, np.ones_like(steps), np.zeros_like(steps)], 1)
    right = np.stack([np.ones_like(steps), -steps, np.zeros_like(steps)], 1)[1:]
    rim = np.concatenate([top, right])
    positions = np.concatenate([[[-1.0, -1.0, 0.0]], rim])
    faces = np.array([[0, k, k + 1] for k in range(1, len(positions) - 1)])
    return quad_scene([mesh(positions, facing(positions, faces, (0, 0, 1)))])


def sub_pixel_grid(cells: int = 24, half: float = 0.4) -> Scene:
    # 2 * 24^2 triangles over 7.6 x 7.6 pixels: each about a third of a pixel across
    s = np.linspace(-half, half, cells + 1)
    x, y = np.meshgrid(s, s, indexing="ij")
    positions = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], 1)
    faces = grid_faces(cells + 1, cells + 1, wrap_cols=False, wrap_rows=False)
    return quad_scene([mesh(positions, facing(positions, faces, (0, 0, 1)))])


def sub_pixel_scattered(count: int = 600) -> Scene:
    rng = np.random.default_rng(4)
    centres = rng.uniform([-1.5, -1.5, -0.5], [1.5, 1.5, 0.5], size=(count, 1, 3))
    corners = centres + rng.uniform(-0.03, 0.03, size=(count, 3, 3))       # about half a pixel across
    positions = corners.reshape(-1, 3)
    faces = np.arange(3 * count).reshape(-1, 3)
    return quad_scene([mesh(positions, facing(positions, faces, (0, 0, 1)))])


def screen_units(pixels: float) -> float:
    """The scene-space size at z = 0 of this many pixels."""
    return pixels / PX_PER_UNIT


def huge_triangle(pixels: float) -> Scene:
    # covers the whole image with its vertices `pixels` away: no edge on screen
    r = screen_units(pixels)
    return quad_scene([mesh([[-r, -r, 0.0], [r, -r, 0.0], [0.0, r, 0.0]], [[0, 1, 2]])])


def huge_quad(pixels: float) -> Scene:
    # two triangles `pixels` across whose shared diagonal crosses the image
    return quad_scene([square(screen_units(pixels))])


def huge_edge_across(pixels: float) -> Scene:
    # a triangle `pixels` across with one edge crossing the image, through no special point at no special angle
    r = screen_units(pixels)
    positions = [[-r, 0.123 - 0.37 * r, 0.0], [r, 0.123 + 0.37 * r, 0.0], [-r, r, 0.0]]
    return quad_scene([mesh(positions, [[0, 1, 2]])])


# -- clipping. near = 0.5, far = 4.5 make the projection's z row exact (-1.25, -1.125), so a vertex at
# eye distance 0.5 has clip z = -w exactly: it lies on the near plane in float32 as in float64.

NEAR_EXACT = {"near": 0.5, "far": 4.5}


def in_near_plane() -> Scene:
    front = square(0.15, z=2.5, material=OTHER)         # eye distance 0.5: window depth 0
    return quad_scene([square(), front], **NEAR_EXACT)


def vertex_on_near_plane() -> Scene:
    return quad_scene([mesh([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 0.1, 2.5]], [[0, 1, 2]])], **NEAR_EXACT)


def vertex_at_eye() -> Scene:
    # clip w = 0 at the eye vertex, which the near plane clips away. A plane through the eye is seen edge-on,
    # so what is left projects to a line: nothing may be drawn (and nothing divided by w = 0)
    return quad_scene([mesh([[-1.0, -1.0, 0.0], [1.0, -0.5, 0.0], [0.0, 0.0, 3.0]], [[0, 1, 2]])])


def behind_eye() -> Scene:
    # a large square behind the camera (unclipped, its projection would land inverted on the image) and a
    # triangle in the eye's own plane (w = 0 at every vertex)
    eye_plane = mesh([[-1.0, -1.0, 3.0], [1.0, -1.0, 3.0], [0.0, 1.0, 3.0]], [[0, 1, 2]])
    return quad_scene([square(3.0, z=5.0), eye_plane])


def beyond_far() -> Scene:
    return quad_scene([square(200.0, z=-150.0)])          # eye distance 153, far = 100


def crossing_far() -> Scene:
    # a floor from beside the eye to 43 units away, with far = 10: the far part is cut off
    floor = [[-20.0, -1.0, 2.0], [20.0, -1.0, 2.0], [20.0, -1.0, -40.0], [-20.0, -1.0, -40.0]]
    return quad_scene([mesh(floor, facing(np.array(floor), np.array([[0, 1, 2], [0, 2, 3]]), (0, 1, 0)))],
                      far=10.0)


# -----------------------------------------------------------------------------------------------------------
# The rasterization cases' own checks


def draws_nothing(frame: Frame) -> None:
    assert not frame.covered.any(), f"{frame.where()}: {frame.covered.sum()} pixels drawn"
    assert_close(frame.image, np.float32(BACKGROUND), 0.0, f"{frame.where()}: image")


def drawn_by(mesh_triangles: range, at=CENTRE) -> Check:
    def check(frame: Frame) -> None:
        i, j = at
        assert frame.ids[j, i] in mesh_triangles, f"{frame.where()}: pixel {at} shows triangle {frame.ids[j, i]}"
    return check


def not_drawn(triangle: int) -> Check:
    def check(frame: Frame) -> None:
        assert not np.any(frame.ids == triangle), f"{frame.where()}: triangle {triangle} drawn"
    return check


# coverage checks: (H, W) counts -> None

def every_pixel_once(counts: np.ndarray) -> None:
    assert np.all(counts == 1), f"counts {np.unique(counts).tolist()}, {np.sum(counts != 1)} pixels not 1"


def no_pixel(counts: np.ndarray) -> None:
    assert not counts.any(), f"{counts.sum()} pixels covered"


def at_most_once(counts: np.ndarray) -> None:
    assert counts.max() <= 1, f"{np.sum(counts > 1)} pixels covered more than once"


# -----------------------------------------------------------------------------------------------------------
# The catalogue

CASES = [
    # rasterization
    Case("degenerate-triangles-only", degenerate_only, (draws_nothing,), coverage=(no_pixel,)),
    Case("edge-on-triangle", edge_on, (not_drawn(2),), coverage=(coverage_as_in(P(edge_on, False)),)),
    Case("slivers", slivers, coverage=(at_most_once, coverage_as_in(P(quad_scene, [square()])))),
    Case("sub-pixel-grid", sub_pixel_grid,
         coverage=(at_most_once, coverage_as_in(P(quad_scene, [square(0.4)])))),
    Case("sub-pixel-scattered", sub_pixel_scattered, coverage=()),
    # Phong shading interpolates the world position from float32 barycentrics of the whole triangle: across a
    # triangle 1e6 px wide a barycentric ulp (6e-8) is 0.06 px, and the shading point lands up to ~0.2 px off
    # (colour errors up to ~1e-2 here). Coverage stays exact: the edge functions are exact integers.
    Case("huge-triangle-1e6-px", P(huge_triangle, 1e6), coverage=(every_pixel_once,), max_abs=HUGE_MAX_ABS),
    Case("huge-quad-1e6-px", P(huge_quad, 1e6), coverage=(every_pixel_once,), max_abs=HUGE_MAX_ABS),
    Case("huge-edge-across-1e6-px", P(huge_edge_across, 1e6), coverage=(), max_abs=HUGE_MAX_ABS),
    # Beyond the 2^20 px guard band a triangle is clipped in float32 clip space: its vertices themselves carry
    # 2^-24 of their distance (6 px at 1e8 px) of rounding, so an edge through the image is placed to within a
    # few pixels and Phong's shading point to within tens. Defined there: finite, every pixel inside covered
    # once, edges within 8 px of the float64 reference's; no agreement of the colours is claimed.
    Case("beyond-guard-band-1e8-px", P(huge_quad, 1e8), coverage=(every_pixel_once,), metric=None),
    Case("beyond-guard-band-edge-1e8-px", P(huge_edge_across, 1e8), coverage=(at_most_once,), metric=None,
         coverage_slack_px=8),
    # clipping
    Case("triangle-in-near-plane", in_near_plane, (drawn_by(range(2, 4)),), coverage=()),
    Case("vertex-on-near-plane", vertex_on_near_plane, coverage=()),
    Case("vertex-at-eye", vertex_at_eye, (draws_nothing,), coverage=(no_pixel,)),
    Case("behind-eye", behind_eye, (draws_nothing,), coverage=(no_pixel,)),
    Case("beyond-far", beyond_far, (draws_nothing,), coverage=(no_pixel,)),
    Case("crossing-far", crossing_far, coverage=()),
]


test_extreme_case = extreme_case_test(CASES)
test_extreme_coverage = extreme_coverage_test(CASES)
