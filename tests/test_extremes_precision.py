"""Extremes of float32 precision (docs/robustness.md, the rows from `offset-1e5` to `coplanar-z-fighting`): a
torus scene moved 1e5 and 1e6 from the origin (in its positions or by its model matrix) or shrunk by 1e-5 must
draw what it draws at the origin, and depths that tie exactly or up to rounding must resolve the same way on
every run, each for every method x model x build against the reference (tests/extremes.py).
"""
from __future__ import annotations

from dataclasses import replace
from functools import partial as P
from typing import Callable

import numpy as np

from clshade import Renderer
from clshade.procedural import torus
from clshade.scene import Material, Scene
from tests.extremes import (AMBIENT, BACKGROUND, LAMP, MAX_ABS, OTHER, Case, Check, Frame, extreme_case_test,
                            fan_square, mesh, quad_scene, reference_frame, renderer_for, same_image_as, square)
from tests.matching import MAX_TIE_FRACTION, match_frames
from tests.scenes import scene_of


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


# -----------------------------------------------------------------------------------------------------------
# The precision cases' own checks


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


# -----------------------------------------------------------------------------------------------------------
# The catalogue

CASES = [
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
]


# no case here has coverage checks (Case.coverage None), so no test_extreme_coverage
test_extreme_case = extreme_case_test(CASES)
