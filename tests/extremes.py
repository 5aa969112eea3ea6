"""What clshade does at the edges of the scene contract: the extremes catalogue (issue 4), one extreme input a row.
Its rows are the cases of the test_extremes_*.py files, one file per part of the contract; this module holds what
they share: the constants, meshes and light rigs, the `Case` row, the `Frame` a run hands to a case's checks, the
checks more than one file uses, and running a case. docs/robustness.md is the catalogue as a table, kept in step
by test_extremes_catalogue.py.

Every case runs for every method x model, in the precise build and the fast-math build (native_ functions and
contracted multiply-adds, which move the results by rounding), on every CPU OpenCL device. Each run checks that
the image is finite and in [0, 1], that drawing it again gives the same bits, that it agrees with the float64
reference renderer where the result is defined, and the case's own documented result. Cases about
rasterization also compare `coverage_counts()` with `coverage_reference()` exactly.

Most cases share a few light rigs and the default exponents (alpha 32, beta 128): specialized kernels are
compiled per kind of light and exponent, so sharing them keeps the number of builds, and the run time, small.
The scenes, references and Renderers are cached here, once for all the files, keyed on the function that builds
the scene.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np
import pytest

from clshade import Renderer
from clshade.device import ComputeDevice
from clshade.meshes import make_mesh
from clshade.procedural import uv_sphere
from clshade.reference import Visibility, coverage_reference, rasterize_reference, shade_reference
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


def coverage_as_in(build_scene: Callable[[], Scene]) -> Callable[[np.ndarray], None]:
    def check(counts: np.ndarray) -> None:
        expected = coverage_reference(scene(build_scene))
        assert np.array_equal(counts, expected), f"{np.sum(counts != expected)} pixels differ from {build_scene}"
    return check


# -----------------------------------------------------------------------------------------------------------
# A row of the catalogue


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


def extreme_case_test(cases: Sequence[Case]) -> Callable:
    """The test of every method x model x build of each of `cases`, for a test_extremes_*.py file to hold as
    test_extreme_case: finite, in [0, 1], the same bits twice, the reference's image, and the case's checks."""
    runs = [(case, method, model, build) for case in cases for build in BUILDS for method in METHODS
            for model in MODELS]

    @pytest.mark.parametrize("case, method, model, build", runs,
                             ids=[f"{c.name}-{method}-{model}-{build}" for c, method, model, build in runs])
    def test_extreme_case(device, case, method, model, build):
        renderer = renderer_for(device, case.scene)
        image = renderer.render(method=method, model=model, math=build)
        frame = Frame(case, scene(case.scene), method, model, build, image, renderer.triangle_ids(math=build),
                      renderer)
        bad = ~np.isfinite(image)
        assert not bad.any(), f"{frame.where()}: {np.any(bad, axis=-1).sum()} pixels NaN or Inf"
        assert image.min() >= 0.0 and image.max() <= 1.0, f"{frame.where()}: outside [0, 1]"
        assert np.array_equal(renderer.render(method=method, model=model, math=build), image), \
            f"{frame.where()}: a second render differs"
        assert_agrees_with_reference(frame)
        for check in case.expect:
            check(frame)
    return test_extreme_case


def extreme_coverage_test(cases: Sequence[Case]) -> Callable:
    """The test of both builds of each of `cases` that checks coverage, for a test_extremes_*.py file to hold as
    test_extreme_coverage: the reference's coverage counts (but within coverage_slack_px of an edge), and the
    case's coverage checks."""
    runs = [(case, build) for case in cases if case.coverage is not None for build in BUILDS]

    @pytest.mark.parametrize("case, build", runs, ids=[f"{c.name}-{build}" for c, build in runs])
    def test_extreme_coverage(device, case, build):
        counts = renderer_for(device, case.scene).coverage_counts(math=build)
        expected = coverage_reference(scene(case.scene))
        differ = np.argwhere((counts != expected) & ~near_an_edge(expected, case.coverage_slack_px))
        assert len(differ) == 0, (f"{case.name} {build}: coverage differs from the reference at {len(differ)} "
                                  f"pixels, first (row, col) {differ[0].tolist()}: {counts[tuple(differ[0])]} vs "
                                  f"{expected[tuple(differ[0])]}")
        for check in case.coverage:
            check(counts)
    return test_extreme_coverage
