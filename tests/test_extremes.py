"""Extreme inputs, one catalogue row each (issue 4): what clshade does at the edges of the scene contract.

Every case runs for every method x model, in the precise build and the fast-math build (native_ functions and
contracted multiply-adds, which move the results by rounding), on every CPU OpenCL device. Each run checks that
the image is finite and in [0, 1], that drawing it again gives the same bits, that it agrees with the float64
reference renderer where the result is defined, and the case's own documented result. Cases about
rasterization also compare `coverage_counts()` with `coverage_reference()` exactly. docs/robustness.md is this
catalogue as a table; the last test keeps the two in step.

Most cases share a few light rigs and the default exponents (alpha 32, beta 128): specialized kernels are
compiled per kind of light and exponent, so sharing them keeps the number of builds, and the run time, small.
"""
from __future__ import annotations

import functools
import re
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Optional, Sequence

import numpy as np
import pytest

from clshade import Renderer, load_scene
from clshade.device import ComputeDevice
from clshade.meshes import make_mesh
from clshade.procedural import grid_faces, torus, uv_sphere
from clshade.reference import Visibility, coverage_reference, rasterize_reference, render_reference, shade_reference
from clshade.scene import Light, Material, Mesh, Scene
from tests.matching import MAX_TIE_FRACTION, match_frames
from tests.scenes import QUAD, scene_of

METHODS = ("flat", "gouraud", "phong")
MODELS = ("phong", "blinn-phong")
BUILDS = ("precise", "fast")

# Agreement with the float64 reference. A precise build differs from it by float32 rounding only: in these
# hand-sized scenes no pixel centre lies within rounding of an edge, so what is left is the lighting's rounding
# (about 1e-6), far below 2e-3 (half an 8-bit step). Fast math computes lengths and powers with native_sqrt and
# native_powr, whose accuracy OpenCL leaves to the implementation: 2e-2 (five 8-bit steps). The larger 48 x 48
# torus images have many edges, where a one-ulp difference may give a pixel to the neighbouring triangle (a
# hard colour step in flat and Gouraud shading): they are held to the reference's triangle ids, those near-ties
# counted, and to MAX_ABS on the pixels whose triangles agree (tests/matching.py).
MAX_ABS = {"precise": 2e-3, "fast": 2e-2}
# A case's own result is a value the equations give in closed form; this allows for the float32 rounding of
# the lighting sum (precise) and for native_ functions (fast).
EXACT = {"precise": 1e-5, "fast": 1e-4}
HUGE_MAX_ABS = {"precise": 2e-2, "fast": 2e-2}   # see the huge-triangle cases

BACKGROUND = (0.05, 0.1, 0.15)
CENTRE = (16, 16)            # (column, row) of the centre pixel of the 33 x 33 images: on the view axis
SIZE = 33

AMBIENT = Light("ambient", color=(0.2, 0.2, 0.2))
SUN = Light("directional", direction=(0.4, 0.5, 1.0), diffuse=(0.8, 0.7, 0.6), specular=(0.6, 0.6, 0.6))
LAMP = Light("point", position=(0.7, 0.9, 1.6), diffuse=(1.0, 0.9, 0.8), specular=(0.8, 0.8, 0.8),
             attenuation=(1.0, 0.2, 0.05))
SUN_RIG = (AMBIENT, SUN)     # the two rigs most cases use: one kind of direct light each
LAMP_RIG = (AMBIENT, LAMP)
SURFACE = Material(ka=(0.5, 0.4, 0.3), kd=(0.7, 0.5, 0.3), ks=(0.5, 0.5, 0.5))       # alpha 32, beta 128
OTHER = Material(ka=(0.2, 0.4, 0.5), kd=(0.2, 0.5, 0.7), ks=(0.3, 0.3, 0.3))

FAN = (np.array([[0.0, 0.0, 0.0], [-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]),
       np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]]))
# One scene-space unit at the quads' depth (z = 0, camera at z = 3, fov 60) in pixels of a 33-pixel image.
PX_PER_UNIT = (SIZE / 2.0) / (3.0 * np.tan(np.radians(30.0)))


# -----------------------------------------------------------------------------------------------------------
# Meshes and scenes


def mesh(positions, faces, material: Material = SURFACE, name: str = "mesh", **options) -> Mesh:
    return make_mesh(name, np.asarray(positions, dtype=np.float64), np.asarray(faces), material=material,
                     **options)


def square(half: float = 1.0, z: float = 0.0, material: Material = SURFACE, **options) -> Mesh:
    """Two triangles, [-half, half]^2 at height z, facing +z; their shared diagonal runs through the origin."""
    positions, faces = QUAD
    return mesh(positions * [half, half, 1.0] + [0.0, 0.0, z], faces, material, "square", **options)


def fan_square(half: float = 1.0, material: Material = SURFACE, **options) -> Mesh:
    """Four triangles around a vertex at the origin, which projects exactly onto CENTRE's pixel centre (so
    Phong shading interpolates exactly that vertex's position and normal there)."""
    positions, faces = FAN
    return mesh(positions * half, faces, material, "fan", **options)


def facing(positions: np.ndarray, faces: np.ndarray, toward) -> np.ndarray:
    """faces reordered so that each one's normal points toward `toward` (its front faces there)."""
    p0, p1, p2 = (positions[faces[:, k]] for k in range(3))
    flip = np.cross(p1 - p0, p2 - p0) @ np.asarray(toward, dtype=np.float64) < 0
    return np.where(flip[:, None], faces[:, ::-1], faces)


def sphere(radius: float = 1.0, material: Material = SURFACE, **options) -> Mesh:
    positions, faces = uv_sphere(12, 24, radius)
    return mesh(positions, faces, material, "sphere", **options)


def quad_scene(meshes: Sequence[Mesh], lights=SUN_RIG, **camera) -> Scene:
    return scene_of(meshes, lights, width=camera.pop("width", SIZE), height=camera.pop("height", SIZE),
                    background=BACKGROUND, **camera)


def ambient_of(material: Material, lights=SUN_RIG) -> np.ndarray:
    """The colour with no direct light at all: ka * I_a."""
    total = sum(np.asarray(light.color) for light in lights if light.type == "ambient")
    return np.clip(np.asarray(material.ka) * total, 0.0, 1.0)


def lit(material: Material, ambient: Light, light: Light, ln: float, power: float) -> np.ndarray:
    """ka I_a + kd (l . n) I_d + ks power I_s, clamped: one directional light, by hand."""
    colour = (np.multiply(material.ka, ambient.color) + ln * np.multiply(material.kd, light.diffuse)
              + power * np.multiply(material.ks, light.specular))
    return np.clip(colour, 0.0, 1.0)


# -- light and surface

def grazing(lz: float) -> Scene:
    # l = normalize(1, 0, lz) on a surface facing +z: l . n = lz. The eye looks along +x, low over the surface,
    # so that the mirror direction of l, nearly -x, points at it: where l . n > 0 there is a highlight.
    light = Light("directional", direction=(1.0, 0.0, lz), diffuse=(0.8, 0.8, 0.8), specular=(1.0, 1.0, 1.0))
    return quad_scene([square(4.0)], (AMBIENT, light), eye=(-3.0, 0.0, 0.5))


def light_behind(kind: str) -> Scene:
    light = (Light("directional", direction=(0.0, 0.0, -1.0)) if kind == "directional"
             else Light("point", position=(0.0, 0.0, -1.0), attenuation=(1.0, 0.2, 0.05)))
    return quad_scene([square()], (AMBIENT, light))


OPPOSITE = Light("directional", direction=(0.0, 0.0, 1.0), diffuse=(0.8, 0.7, 0.6), specular=(1.0, 1.0, 1.0))


def light_opposite_view() -> Scene:
    # The eye looks at the back of a surface lit from the front: at the centre pixel v = (0, 0, -1) = -l, so
    # l + v = 0 exactly and Blinn-Phong has no halfway vector.
    return quad_scene([square()], (AMBIENT, OPPOSITE), eye=(0.0, 0.0, -3.0))


def light_on_surface(attenuation) -> Scene:
    # The light sits on the fan's centre vertex: d = 0 exactly where CENTRE's pixel is shaded.
    light = Light("point", position=(0.0, 0.0, 0.0), diffuse=(0.9, 0.9, 0.9), specular=(1.0, 1.0, 1.0),
                  attenuation=attenuation)
    return quad_scene([fan_square()], (AMBIENT, light))


def light_very_close() -> Scene:
    # att(d) = 1 / d^2 and d = 1e-3 above the centre vertex: att = 1e6 there.
    light = Light("point", position=(0.0, 0.0, 1e-3), diffuse=(0.9, 0.9, 0.9), specular=(1.0, 1.0, 1.0),
                  attenuation=(0.0, 0.0, 1.0))
    return quad_scene([fan_square()], (AMBIENT, light))


def bright_light(intensity: float) -> Scene:
    light = replace(LAMP, diffuse=(intensity,) * 3, specular=(intensity,) * 3)
    return quad_scene([sphere()], (AMBIENT, light))


def many_lights(count: int = 300) -> Scene:
    # points spread over a sphere of radius 4 (a Fibonacci lattice), dim enough that the sum stays below 1
    k = np.arange(count) + 0.5
    polar, azimuth = np.arccos(1.0 - 2.0 * k / count), np.pi * (1.0 + 5.0 ** 0.5) * k
    points = 4.0 * np.stack([np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), np.cos(polar)], 1)
    lights = [Light("point", position=tuple(p), diffuse=(2.0 / count,) * 3, specular=(1.0 / count,) * 3,
                    attenuation=(1.0, 0.1, 0.02)) for p in points]
    return quad_scene([sphere()], (AMBIENT, *lights))


def no_lights() -> Scene:
    return quad_scene([square()], ())


# -- shininess: a headlight (l = (0, 0, 1)) on the fan, so l . n = 1 everywhere and r . v = n . h = 1 exactly
# at CENTRE, where the view ray meets the centre vertex

HEADLIGHT = Light("directional", direction=(0.0, 0.0, 1.0), diffuse=(0.8, 0.7, 0.6), specular=(0.6, 0.6, 0.6))


def shininess_material(alpha: float, beta: Optional[float] = None) -> Material:
    return replace(SURFACE, shininess=alpha, blinn_shininess=alpha if beta is None else beta)


def shininess(alpha: float, beta: Optional[float] = None) -> Scene:
    return quad_scene([fan_square(material=shininess_material(alpha, beta))], (AMBIENT, HEADLIGHT))


FULL_HIGHLIGHT = lit(SURFACE, AMBIENT, HEADLIGHT, 1.0, 1.0)
NO_HIGHLIGHT = lit(SURFACE, AMBIENT, HEADLIGHT, 1.0, 0.0)


# -- normals

def zero_interpolated_normal(normals: str = "file") -> Scene:
    # File normals +z, +x, -z, -x at the square's corners: along the diagonal v0-v2 they interpolate to
    # (b0 - b2) z, which is exactly 0 at its midpoint, the centre pixel; nowhere else is the sum 0.
    positions, faces = QUAD
    file_normals = [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]]
    options = {"vertex_normals": file_normals} if normals == "file" else {}
    return quad_scene([mesh(positions, faces, normals=normals, **options)])


TRIANGLE = np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]])


def cancelling_faces(both: bool = True) -> Scene:
    # The same triangle twice, in opposite windings, on the same three vertices: every vertex normal is the sum
    # of two opposite face normals, 0. Both tie in depth: the first (counter-clockwise, facing +z) is drawn.
    if both:
        return quad_scene([mesh(TRIANGLE, [[0, 1, 2], [0, 2, 1]])])
    return quad_scene([mesh(TRIANGLE, [[0, 1, 2]], normals="face")])


def isolated_vertices(far: Optional[float] = 3.0) -> Scene:
    # vertices no face uses (normal 0): inside the square, away from it, and on a used vertex's position
    positions, faces = QUAD
    if far is not None:
        positions = np.concatenate([positions, [[0.5, 0.5, 0.0], [far, -2.0, 1.0], [-1.0, -1.0, 0.0]]])
    return quad_scene([mesh(positions, faces)])


DEGENERATE_FACES = [[0, 0, 1], [1, 0, 3], [2, 2, 2]]   # repeated vertices; v1, v0, v3 are collinear


def degenerate_faces_in_mesh(with_degenerate: bool = True) -> Scene:
    positions, faces = FAN
    if with_degenerate:
        faces = np.concatenate([faces, DEGENERATE_FACES])
    left = mesh(positions * 0.6 - [0.7, 0.0, 0.0], faces, name="vertex normals")
    right = mesh(positions * 0.6 + [0.7, 0.0, 0.0], faces, OTHER, name="face normals", normals="face")
    return quad_scene([left, right])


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


# -- precision: the same scene at the origin, moved far away, or shrunk

def offset_scene(offset=(0.0, 0.0, 0.0), scale: float = 1.0, by_matrix: bool = False) -> Scene:
    offset = np.asarray(offset, dtype=np.float64)
    positions, faces = torus(24, 12)
    material = Material(ka=(0.3, 0.3, 0.3), kd=(0.7, 0.4, 0.2), ks=(0.6, 0.6, 0.6))
    if by_matrix:
        matrix = np.eye(4)
        matrix[:3, :3] *= scale
        matrix[:3, 3] = offset
        ring = mesh(positions, faces, material, matrix=matrix)
    else:
        ring = mesh(positions * scale + offset, faces, material)
    a, b, c = LAMP.attenuation
    lamp = replace(LAMP, position=tuple(np.asarray(LAMP.position) * scale + offset),
                   attenuation=(a, b / scale, c / scale ** 2))     # the same att at the scaled distances
    return scene_of([ring], (AMBIENT, lamp), width=48, height=48, eye=tuple(np.array([0.3, 1.8, 2.6]) * scale + offset),
                    target=tuple(offset), fov_y=50.0, near=0.1 * scale, far=100.0 * scale, background=BACKGROUND)


# -- depth ties

def identical_meshes(count: int = 2) -> Scene:
    return quad_scene([square(), square(material=OTHER)][:count])


TILT = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.6, -0.8, 0.0], [0.0, 0.8, 0.6, 0.0], [0.0, 0.0, 0.0, 1.0]])


def z_fighting(which: str = "both") -> Scene:
    # one tilted plane twice, tessellated differently (2 and 4 triangles): equal depths up to rounding
    first, second = square(matrix=TILT), fan_square(material=OTHER, matrix=TILT)
    return quad_scene({"both": [first, second], "first": [first], "second": [second]}[which])


# -- image and camera

def one_pixel() -> Scene:
    return quad_scene([fan_square()], width=1, height=1)


def one_row() -> Scene:
    # fov_y 60 and an aspect of 48: a strip 60 wide at distance 3 spans 17 of the 48 pixels
    positions, faces = QUAD
    return quad_scene([mesh(positions * [30.0, 1.0, 1.0], faces)], width=48, height=1)


def narrow_fov() -> Scene:
    # a sphere of radius 1e-5 at distance 3 fills a third of a 1e-3 degree field of view
    return quad_scene([sphere(1e-5)], fov_y=1e-3, near=2.5, far=3.5)


def wide_fov() -> Scene:
    # inside a cube (faces inward) with a light at the eye and fov 179.9: nearly every pixel sees a side wall
    # at a ray 89.9 degrees off the view axis. 33 x 32 pixels: no pixel centre on the cube's edges' images.
    corners = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    quads = [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    faces = np.array([tri for a, b, c, d in quads for tri in ([a, b, c], [a, c, d])])
    centroids = corners[faces].mean(axis=1)
    faces = np.array([facing(corners, f[None], -c)[0] for f, c in zip(faces, centroids)])
    headlamp = Light("point", position=(0.0, 0.0, 0.0), diffuse=(0.9, 0.9, 0.9), specular=(0.5, 0.5, 0.5))
    return scene_of([mesh(corners, faces, normals="face")], (AMBIENT, headlamp), width=33, height=32,
                    eye=(0.0, 0.0, 0.0), target=(0.0, 0.0, -1.0), fov_y=179.9, near=1e-4, far=10.0,
                    background=BACKGROUND)


STRETCH = np.diag([1.6, 0.6, 1.0, 1.0])
STRETCH[:3, 3] = [0.1, 0.2, 0.0]
MIRROR = np.diag([-1.2, 0.8, 1.0, 1.0])


def stretched(pre_transformed: bool = False) -> Scene:
    positions, faces = uv_sphere(12, 24)
    if pre_transformed:   # the same ellipsoid given in its own coordinates
        return quad_scene([mesh(positions @ STRETCH[:3, :3].T + STRETCH[:3, 3], faces)])
    return quad_scene([mesh(positions, faces, matrix=STRETCH)])


def mirrored() -> Scene:
    # the mirror reverses every triangle's winding on screen: with cull = "back" the near half (now clockwise)
    # is culled and the far half is seen from inside
    return quad_scene([sphere(matrix=MIRROR)], cull="back")


# -----------------------------------------------------------------------------------------------------------
# What a run hands to a case's checks


@dataclass
class Frame:
    case: "Case"
    scene: Scene
    method: str
    model: str
    build: str
    image: np.ndarray      # (H, W, 3) float32
    ids: np.ndarray        # (H, W) int32, the triangle drawn at each pixel, -1 for the background
    renderer: Renderer

    @property
    def covered(self) -> np.ndarray:
        return self.ids >= 0

    @property
    def atol(self) -> float:
        return EXACT[self.build]

    def render(self, build_scene: Callable[[], Scene]) -> np.ndarray:
        """Another scene drawn with this frame's method, model and build on this frame's device."""
        other = renderer_for(self.renderer.device, build_scene)
        return other.render(method=self.method, model=self.model, math=self.build)

    def where(self) -> str:
        return f"{self.case.name} {self.method}/{self.model}/{self.build}"


Check = Callable[[Frame], None]


def assert_close(actual: np.ndarray, expected, atol: float, what: str) -> None:
    actual = np.asarray(actual, dtype=np.float64)
    error = np.abs(actual - np.broadcast_to(expected, actual.shape))
    if error.size and error.max() > atol:
        at = tuple(int(k) for k in np.unravel_index(np.argmax(error), error.shape))   # (..., channel)
        raise AssertionError(f"{what}: max abs error {error.max():.3g} > {atol:.3g} at {at}: got "
                             f"{actual[at[:-1]] if actual.ndim > 1 else actual}, expected "
                             f"{np.broadcast_to(expected, actual.shape)[at[:-1]]}")


def for_methods(methods: Sequence[str], check: Check) -> Check:
    """`check`, applied only to frames shaded with one of `methods`."""
    def applied(frame: Frame) -> None:
        if frame.method in methods:
            check(frame)
    return applied


def covered_pixels_are(colour, atol: Optional[float] = None) -> Check:
    def check(frame: Frame) -> None:
        assert frame.covered.any(), f"{frame.where()}: nothing drawn"
        tolerance = frame.atol if atol is None else atol
        assert_close(frame.image[frame.covered], colour, tolerance, f"{frame.where()}: covered pixels")
    return check


def pixel_is(colour, at=CENTRE, atol: Optional[float] = None) -> Check:
    def check(frame: Frame) -> None:
        i, j = at
        assert frame.ids[j, i] >= 0, f"{frame.where()}: pixel {at} is not covered"
        tolerance = frame.atol if atol is None else atol
        assert_close(frame.image[j, i][None], colour, tolerance, f"{frame.where()}: pixel {at}")
    return check


def beyond_radius_pixels_are(colour, radius: float) -> Check:
    """Covered pixels farther than `radius` pixels from CENTRE have this colour."""
    def check(frame: Frame) -> None:
        rows, cols = np.indices(frame.ids.shape)
        away = frame.covered & (np.hypot(cols - CENTRE[0], rows - CENTRE[1]) > radius)
        assert_close(frame.image[away], colour, frame.atol, f"{frame.where()}: pixels beyond {radius} px")
    return check


def draws_nothing(frame: Frame) -> None:
    assert not frame.covered.any(), f"{frame.where()}: {frame.covered.sum()} pixels drawn"
    assert_close(frame.image, np.float32(BACKGROUND), 0.0, f"{frame.where()}: image")


def same_image_as(build_scene: Callable[[], Scene], atol=None) -> Check:
    """The image equals clshade's image of another scene: bit for bit, or within atol (a number, or a number
    per build)."""
    def check(frame: Frame) -> None:
        other = frame.render(build_scene)
        tolerance = atol[frame.build] if isinstance(atol, dict) else atol
        if tolerance is None:
            differ = np.argwhere(np.any(frame.image != other, axis=-1))
            assert len(differ) == 0, (f"{frame.where()}: {len(differ)} pixels differ from {build_scene}, first "
                                      f"(row, col) {differ[0].tolist()}: {frame.image[tuple(differ[0])]} vs "
                                      f"{other[tuple(differ[0])]}")
        else:
            assert_close(frame.image, other, tolerance, f"{frame.where()}: against {build_scene}")
    return check


def pixel_as_in(build_scene: Callable[[], Scene], at=CENTRE) -> Check:
    def check(frame: Frame) -> None:
        i, j = at
        assert_close(frame.image[j, i][None], frame.render(build_scene)[j, i], frame.atol,
                     f"{frame.where()}: pixel {at} against {build_scene}")
    return check


def same_scene_as(build_scene: Callable[[], Scene]) -> Check:
    """The kernels draw the same triangles, within the reference tolerance, as for `build_scene` (the same
    picture at the origin and unit scale)."""
    def check(frame: Frame) -> None:
        other = renderer_for(frame.renderer.device, build_scene)
        result = match_frames(frame.image, frame.ids, frame.render(build_scene),
                              other.triangle_ids(math=frame.build))
        assert result.id_mismatches <= MAX_TIE_FRACTION * result.covered, f"{frame.where()}: {result}"
        assert result.max_abs <= MAX_ABS[frame.build], f"{frame.where()}: against {build_scene}: {result}"
    return check


def saturated_or_ambient(material: Material, lights) -> Check:
    """Every covered pixel is white (a light so bright that any l . n > 0 saturates) or ambient only."""
    def check(frame: Frame) -> None:
        pixels = frame.image[frame.covered].astype(np.float64)
        white = np.all(pixels == 1.0, axis=-1)
        dark = np.all(np.abs(pixels - ambient_of(material, lights)) <= frame.atol, axis=-1)
        assert white.any() and np.all(white | dark), (
            f"{frame.where()}: {np.sum(~(white | dark))} pixels neither white nor ambient, "
            f"e.g. {pixels[~(white | dark)][:3].tolist()}")
    return check


def each_pixel_from_one_mesh(*scenes: Callable[[], Scene]) -> Check:
    """Every covered pixel is one of the meshes, drawn alone by the reference, within the reference tolerance."""
    def check(frame: Frame) -> None:
        alone = [reference_frame(build_scene, frame.method, frame.model)[0] for build_scene in scenes]
        error = np.min([np.abs(frame.image - image).max(axis=-1) for image in alone], axis=0)
        bad = frame.covered & (error > MAX_ABS[frame.build])
        assert not bad.any(), (f"{frame.where()}: {bad.sum()} pixels match no mesh drawn alone, first (row, col) "
                               f"{np.argwhere(bad)[0].tolist()}")
    return check


def a_fresh_renderer_gives_the_same_bits(frame: Frame) -> None:
    fresh = Renderer(frame.scene, device=frame.renderer.device)
    assert np.array_equal(fresh.render(method=frame.method, model=frame.model, math=frame.build), frame.image)


def drawn_by(mesh_triangles: range, at=CENTRE) -> Check:
    def check(frame: Frame) -> None:
        i, j = at
        assert frame.ids[j, i] in mesh_triangles, f"{frame.where()}: pixel {at} shows triangle {frame.ids[j, i]}"
    return check


def not_drawn(triangle: int) -> Check:
    def check(frame: Frame) -> None:
        assert not np.any(frame.ids == triangle), f"{frame.where()}: triangle {triangle} drawn"
    return check


def highlight_somewhere(frame: Frame) -> None:
    assert frame.image.max() > ambient_of(SURFACE).max() + 0.05, f"{frame.where()}: no highlight"


def uses_the_generic_kernel(frame: Frame) -> None:
    assert frame.renderer.variant(method=frame.method, model=frame.model, math=frame.build).light_types is None


def drawn_triangles_face_away(frame: Frame) -> None:
    """Culling by on-screen winding: after a mirror, the triangles drawn are the world-space back faces."""
    (only,) = frame.scene.meshes
    linear = only.matrix[:3, :3]
    normals = only.face_normals @ np.linalg.inv(linear)            # rows: (M^-T n)^T
    centroids = only.positions[only.faces].mean(axis=1) @ linear.T + only.matrix[:3, 3]
    drawn = np.unique(frame.ids[frame.covered])
    toward_eye = np.asarray(frame.scene.camera.eye) - centroids[drawn]
    assert len(drawn) > 0 and np.all(np.einsum("ij,ij->i", normals[drawn], toward_eye) < 0), frame.where()


# coverage checks: (H, W) counts -> None

def every_pixel_once(counts: np.ndarray) -> None:
    assert np.all(counts == 1), f"counts {np.unique(counts).tolist()}, {np.sum(counts != 1)} pixels not 1"


def no_pixel(counts: np.ndarray) -> None:
    assert not counts.any(), f"{counts.sum()} pixels covered"


def at_most_once(counts: np.ndarray) -> None:
    assert counts.max() <= 1, f"{np.sum(counts > 1)} pixels covered more than once"


def coverage_as_in(build_scene: Callable[[], Scene]) -> Callable[[np.ndarray], None]:
    def check(counts: np.ndarray) -> None:
        expected = coverage_reference(scene(build_scene))
        assert np.array_equal(counts, expected), f"{np.sum(counts != expected)} pixels differ from {build_scene}"
    return check


# -----------------------------------------------------------------------------------------------------------
# The catalogue


@dataclass(frozen=True)
class Case:
    """One row of docs/robustness.md: a scene, and what clshade must do with it.

    metric: how the image is compared with the float64 reference ("max_abs" over every pixel; "ids": the
    reference's triangle at every pixel but counted near-ties, and max abs where they agree; or None where the
    result is defined only up to rounding, e.g. z-fighting); expect: the case's own documented result;
    coverage: None, or checks of coverage_counts() after it has been compared with coverage_reference().
    """

    name: str
    scene: Callable[[], Scene]
    expect: tuple[Check, ...] = ()
    metric: Optional[str] = "max_abs"
    coverage: Optional[tuple[Callable[[np.ndarray], None], ...]] = None
    max_abs: Optional[dict] = None          # a tolerance other than MAX_ABS, with the reason at the case
    coverage_slack_px: int = 0              # coverage may differ this close to an edge of the reference's


P = functools.partial
AMBIENT_ONLY = ambient_of(SURFACE)

CASES = [
    # light and surface
    Case("grazing-light-in-plane", P(grazing, 0.0), (covered_pixels_are(AMBIENT_ONLY),)),
    Case("grazing-light-1e-7-above", P(grazing, 1e-7), (for_methods(["phong"], highlight_somewhere),)),
    Case("grazing-light-1e-7-below", P(grazing, -1e-7), (covered_pixels_are(AMBIENT_ONLY),)),
    Case("directional-light-behind", P(light_behind, "directional"), (covered_pixels_are(AMBIENT_ONLY),)),
    Case("point-light-behind", P(light_behind, "point"), (covered_pixels_are(AMBIENT_ONLY),)),
    Case("light-opposite-view", light_opposite_view,
         (covered_pixels_are(lit(SURFACE, AMBIENT, OPPOSITE, 1.0, 0.0)),)),
    Case("light-on-surface", P(light_on_surface, (1.0, 0.0, 0.0)),
         (pixel_is(AMBIENT_ONLY), covered_pixels_are(AMBIENT_ONLY, atol=1e-3))),
    Case("light-on-surface-inverse-square", P(light_on_surface, (0.0, 0.0, 1.0)), (pixel_is(AMBIENT_ONLY),)),
    Case("light-1e-3-away-inverse-square", light_very_close,
         (for_methods(["gouraud", "phong"], pixel_is((1.0, 1.0, 1.0))),)),
    Case("light-1e30", P(bright_light, 1e30),
         (for_methods(["flat", "phong"], saturated_or_ambient(SURFACE, LAMP_RIG)),)),
    Case("light-3e38-sum-overflows", P(bright_light, 3e38),
         (for_methods(["flat", "phong"], saturated_or_ambient(SURFACE, LAMP_RIG)),)),
    Case("300-point-lights", many_lights, (uses_the_generic_kernel,)),
    Case("no-lights", no_lights, (covered_pixels_are((0.0, 0.0, 0.0), atol=0.0),)),
    # shininess
    Case("shininess-0", P(shininess, 0.0), (covered_pixels_are(FULL_HIGHLIGHT),)),
    Case("shininess-1e-6", P(shininess, 1e-6), (covered_pixels_are(FULL_HIGHLIGHT, atol=1e-4),)),
    Case("shininess-1e4", P(shininess, 1e4),
         (for_methods(["gouraud", "phong"], pixel_is(FULL_HIGHLIGHT)),
          for_methods(["phong"], beyond_radius_pixels_are(NO_HIGHLIGHT, 4.0)))),
    Case("shininess-1e6", P(shininess, 1e6),
         (for_methods(["gouraud", "phong"], pixel_is(FULL_HIGHLIGHT)),
          for_methods(["phong"], beyond_radius_pixels_are(NO_HIGHLIGHT, 1.0)))),
    Case("shininess-1e38-beta-4e38", P(shininess, 1e38, 4e38),
         (for_methods(["gouraud", "phong"], pixel_is(FULL_HIGHLIGHT)),
          for_methods(["phong"], beyond_radius_pixels_are(NO_HIGHLIGHT, 1.0)))),
    # normals
    Case("zero-interpolated-normal", zero_interpolated_normal,
         (for_methods(["phong"], pixel_as_in(P(zero_interpolated_normal, "face"))),)),
    Case("cancelling-vertex-normals", cancelling_faces, (same_image_as(P(cancelling_faces, False), atol=1e-5),),
         coverage=()),
    Case("isolated-vertices", isolated_vertices, (same_image_as(P(isolated_vertices, None), atol=1e-5),)),
    Case("isolated-vertex-1e6-away", P(isolated_vertices, 1e6),
         (same_image_as(P(isolated_vertices, None), atol=MAX_ABS),)),
    Case("degenerate-faces-in-mesh", degenerate_faces_in_mesh, (same_image_as(P(degenerate_faces_in_mesh, False)),),
         coverage=(coverage_as_in(P(degenerate_faces_in_mesh, False)),)),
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
    # precision
    Case("offset-1e5", P(offset_scene, (1e5, -1e5, 1e5)), (same_scene_as(offset_scene),), metric="ids"),
    Case("offset-1e6", P(offset_scene, (1e6, 1e6, -1e6)), (same_scene_as(offset_scene),), metric="ids"),
    Case("offset-1e6-by-matrix", P(offset_scene, (-1e6, 1e6, 1e6), by_matrix=True), (same_scene_as(offset_scene),),
         metric="ids"),
    Case("tiny-1e-5", P(offset_scene, scale=1e-5), (same_scene_as(offset_scene),), metric="ids"),
    # depth ties
    Case("identical-triangles-two-meshes", identical_meshes,
         (same_image_as(P(identical_meshes, 1)), a_fresh_renderer_gives_the_same_bits)),
    Case("coplanar-z-fighting", z_fighting,
         (each_pixel_from_one_mesh(P(z_fighting, "first"), P(z_fighting, "second")),
          a_fresh_renderer_gives_the_same_bits), metric=None),
    # image and camera
    Case("image-1x1", one_pixel),
    Case("image-48x1", one_row),
    Case("fov-1e-3", narrow_fov),
    Case("fov-179.9", wide_fov, coverage=()),
    Case("non-uniform-scale", stretched, (for_methods(["flat"], same_image_as(P(stretched, True), atol=1e-4)),)),
    Case("mirror-culled-by-screen-winding", mirrored, (drawn_triangles_face_away,), coverage=()),
]


# -----------------------------------------------------------------------------------------------------------
# Running a case

_COMPUTE: dict[int, ComputeDevice] = {}
_RENDERERS: dict[tuple[int, Callable], Renderer] = {}


@functools.lru_cache(maxsize=None)
def scene(build_scene: Callable[[], Scene]) -> Scene:
    return build_scene()


@functools.lru_cache(maxsize=None)
def reference_frame(build_scene: Callable[[], Scene], method: str, model: str) -> tuple[np.ndarray, np.ndarray]:
    """The reference's image and triangle ids."""
    visibility = reference_visibility(build_scene)
    return shade_reference(scene(build_scene), visibility, method=method, model=model), visibility.triangle


@functools.lru_cache(maxsize=None)
def reference_visibility(build_scene: Callable[[], Scene]) -> Visibility:
    return rasterize_reference(scene(build_scene))


def renderer_for(device, build_scene: Callable[[], Scene]) -> Renderer:
    """One Renderer per device and scene, all on one ComputeDevice per device: kernels built once are kept."""
    compute = device if isinstance(device, ComputeDevice) else _COMPUTE.setdefault(device.index,
                                                                                   ComputeDevice(device))
    key = (compute.info.index, build_scene)
    if key not in _RENDERERS:
        _RENDERERS[key] = Renderer(scene(build_scene), device=compute)
    return _RENDERERS[key]


def assert_agrees_with_reference(frame: Frame) -> None:
    reference, reference_ids = reference_frame(frame.case.scene, frame.method, frame.model)
    tolerance = (frame.case.max_abs or MAX_ABS)[frame.build]
    if frame.case.metric == "max_abs":
        assert_close(frame.image, reference, tolerance, f"{frame.where()}: against the reference")
    elif frame.case.metric == "ids":
        result = match_frames(frame.image, frame.ids, reference, reference_ids)
        assert result.id_mismatches <= MAX_TIE_FRACTION * result.covered, f"{frame.where()}: {result}"
        assert result.max_abs <= tolerance, f"{frame.where()}: {result}"


def near_an_edge(coverage: np.ndarray, pixels: int) -> np.ndarray:
    """Pixels within `pixels` (Chebyshev distance) of one whose coverage differs from a neighbour's."""
    edge = np.zeros(coverage.shape, dtype=bool)
    edge[:, 1:] |= coverage[:, 1:] != coverage[:, :-1]
    edge[:, :-1] |= coverage[:, 1:] != coverage[:, :-1]
    edge[1:] |= coverage[1:] != coverage[:-1]
    edge[:-1] |= coverage[1:] != coverage[:-1]
    near = edge.copy()
    for _ in range(pixels):
        grown = near.copy()
        grown[1:] |= near[:-1]
        grown[:-1] |= near[1:]
        grown[:, 1:] |= near[:, :-1]
        grown[:, :-1] |= near[:, 1:]
        near = grown
    return near if pixels else np.zeros(coverage.shape, dtype=bool)


RUNS = [(case, method, model, build) for case in CASES for build in BUILDS for method in METHODS for model in MODELS]


@pytest.mark.parametrize("case, method, model, build", RUNS,
                         ids=[f"{c.name}-{method}-{model}-{build}" for c, method, model, build in RUNS])
def test_extreme_case(device, case, method, model, build):
    renderer = renderer_for(device, case.scene)
    image = renderer.render(method=method, model=model, math=build)
    frame = Frame(case, scene(case.scene), method, model, build, image, renderer.triangle_ids(math=build), renderer)
    bad = ~np.isfinite(image)
    assert not bad.any(), f"{frame.where()}: {np.any(bad, axis=-1).sum()} pixels NaN or Inf"
    assert image.min() >= 0.0 and image.max() <= 1.0, f"{frame.where()}: outside [0, 1]"
    assert np.array_equal(renderer.render(method=method, model=model, math=build), image), \
        f"{frame.where()}: a second render differs"
    assert_agrees_with_reference(frame)
    for check in case.expect:
        check(frame)


COVERAGE_CASES = [(case, build) for case in CASES if case.coverage is not None for build in BUILDS]


@pytest.mark.parametrize("case, build", COVERAGE_CASES, ids=[f"{c.name}-{build}" for c, build in COVERAGE_CASES])
def test_extreme_coverage(device, case, build):
    counts = renderer_for(device, case.scene).coverage_counts(math=build)
    expected = coverage_reference(scene(case.scene))
    differ = np.argwhere((counts != expected) & ~near_an_edge(expected, case.coverage_slack_px))
    assert len(differ) == 0, (f"{case.name} {build}: coverage differs from the reference at {len(differ)} pixels, "
                              f"first (row, col) {differ[0].tolist()}: {counts[tuple(differ[0])]} vs "
                              f"{expected[tuple(differ[0])]}")
    for check in case.coverage:
        check(counts)


def test_a_scene_file_can_ask_for_a_beta_past_float32(tmp_path):
    # The loader refuses shininess whose default beta, 4 * alpha, overflows float64, but not one whose beta
    # overflows only float32: that is the scene of "shininess-1e38-beta-4e38", and it must render finitely.
    path = tmp_path / "scene.toml"
    path.write_text("[output]\nwidth = 8\nheight = 8\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n"
                    "[[mesh]]\nvertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]\nfaces = [[0, 1, 2]]\n"
                    "[mesh.material]\nshininess = 1e38\n")
    assert load_scene(path).meshes[0].material.blinn_shininess == 4e38 > float(np.finfo(np.float32).max)


def test_the_robustness_table_lists_every_case():
    table = (Path(__file__).resolve().parent.parent / "docs" / "robustness.md").read_text()
    assert re.findall(r"^\| `([^`]+)` \|", table, flags=re.MULTILINE) == [case.name for case in CASES]
