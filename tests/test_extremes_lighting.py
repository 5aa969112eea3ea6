"""Extremes of the lighting equation's inputs (docs/robustness.md, the rows from `grazing-light-in-plane` to
`degenerate-faces-in-mesh`): lights grazing, behind, on or next to the surface, overflowing intensities, more
lights than the kernels specialize, none at all; shininess from 0 to past float32's range; and normals that
interpolate or sum to zero, vertices no face uses and degenerate faces, each for every method x model x build
against the reference (tests/extremes.py) and the case's own documented result.
"""
from __future__ import annotations

from dataclasses import replace
from functools import partial as P
from typing import Callable, Optional

import numpy as np

from clshade import load_scene
from clshade.scene import Light, Material, Scene
from tests.extremes import (AMBIENT, CENTRE, FAN, LAMP, LAMP_RIG, MAX_ABS, OTHER, SUN_RIG, SURFACE, Case, Check,
                            Frame, assert_close, coverage_as_in, extreme_case_test, extreme_coverage_test,
                            fan_square, for_methods, mesh, quad_scene, same_image_as, sphere, square)
from tests.scenes import QUAD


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


# -----------------------------------------------------------------------------------------------------------
# The lighting cases' own checks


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


def pixel_as_in(build_scene: Callable[[], Scene], at=CENTRE) -> Check:
    def check(frame: Frame) -> None:
        i, j = at
        assert_close(frame.image[j, i][None], frame.render(build_scene)[j, i], frame.atol,
                     f"{frame.where()}: pixel {at} against {build_scene}")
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


def highlight_somewhere(frame: Frame) -> None:
    assert frame.image.max() > ambient_of(SURFACE).max() + 0.05, f"{frame.where()}: no highlight"


def uses_the_generic_kernel(frame: Frame) -> None:
    assert frame.renderer.variant(method=frame.method, model=frame.model, math=frame.build).light_types is None


# -----------------------------------------------------------------------------------------------------------
# The catalogue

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
]


test_extreme_case = extreme_case_test(CASES)
test_extreme_coverage = extreme_coverage_test(CASES)


def test_a_scene_file_can_ask_for_a_beta_past_float32(tmp_path):
    # The loader refuses shininess whose default beta, 4 * alpha, overflows float64, but not one whose beta
    # overflows only float32: that is the scene of "shininess-1e38-beta-4e38", and it must render finitely.
    path = tmp_path / "scene.toml"
    path.write_text("[output]\nwidth = 8\nheight = 8\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n"
                    "[[mesh]]\nvertices = [[-1, -1, 0], [1, -1, 0], [0, 1, 0]]\nfaces = [[0, 1, 2]]\n"
                    "[mesh.material]\nshininess = 1e38\n")
    assert load_scene(path).meshes[0].material.blinn_shininess == 4e38 > float(np.finfo(np.float32).max)
