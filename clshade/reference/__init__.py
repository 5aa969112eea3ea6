"""The float64 NumPy reference renderer: the oracle the OpenCL pipeline is tested against.

Written for clarity, not speed, and sharing nothing with the kernels: its own camera matrices (camera.py: the
perspective, orthographic and OpenCV forms of the contract), near-plane and guard-band clipping, integer
rasterizer with the top-left rule, depth test, and one lighting function that flat, Gouraud and Phong shading
all call (they differ in *where* they light, never in *how*).

The stages, in the order `render_reference` runs them:

1. `_prepare` (geometry.py): every triangle of every mesh to eye-relative world space (float64, eye subtracted
   first so a scene far from the origin is as precise as one at it), normals by the inverse transpose, view
   depths and clip coordinates through the camera's `_View` (camera.py).
2. `_clip_polygon` (raster.py): Sutherland-Hodgman against the near plane (z >= -w) and a guard band far outside
   the image (so snapped integer coordinates stay well inside int64); each polygon vertex carries its
   barycentrics in the original triangle, so every attribute is interpolated from the original three vertices.
3. `_rasterize_triangle` (raster.py): window coordinates snapped to 1/256 pixel, integer edge functions,
   top-left rule, perspective-correct barycentrics, window depth; only for the pixels of the `_Window` asked
   for (the whole image, or a `crop` of it, always with the full image's projection).
4. `rasterize_reference` (raster.py): depth test (nearest window z; lower triangle index wins exact ties) into
   a visibility buffer of triangle ids and barycentrics.
5. `_shade` (shading.py): lighting per triangle (flat), per vertex (Gouraud) or per fragment (Phong) with
   `lighting`; v toward the eye, or for an orthographic camera the same vector opposite the viewing direction
   everywhere. `shade_reference` is this stage on its own.

With `[output] samples` above 1, `render_reference` renders the contract's samples and averages them
(samples.py: supersampled, or multisampled with sample_shading "pixel"); `render_ideal` integrates each pixel
over a fine regular grid, the ideal image the trade is measured against.

`render_reference_outputs` (outputs.py) gives, from one visibility buffer, the contract's per-pixel outputs
in float64: the colour of stage 5 and the depth, normal, position, ids, barycentrics and mask of the visible
fragments.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from clshade.reference.camera import look_at, look_at_rotation, opencv_projection, orthographic, perspective
from clshade.reference.outputs import OUTPUTS, render_reference_outputs
from clshade.reference.raster import Visibility, coverage_reference, rasterize_reference, rasterize_samples
from clshade.reference.samples import (IDEAL_GRID, SAMPLE_POSITIONS, grid_positions, render_ideal,
                                       render_ideal_crops, render_sampled)
# _eye_relative_lights: for bench/exact_sphere.py
from clshade.reference.shading import _eye_relative_lights, lighting, shade_reference  # noqa: F401
from clshade.scene import Scene

__all__ = ["IDEAL_GRID", "OUTPUTS", "SAMPLE_POSITIONS", "Visibility", "coverage_reference", "grid_positions",
           "lighting", "look_at", "look_at_rotation", "opencv_projection", "orthographic", "perspective",
           "rasterize_reference", "rasterize_samples", "render_ideal", "render_ideal_crops", "render_reference",
           "render_reference_frame", "render_reference_outputs", "render_sampled",
           "shade_reference"]


def render_reference(scene: Scene, *, method: Optional[str] = None, model: Optional[str] = None,
                     renormalize: Optional[bool] = None, crop: Optional[tuple[int, int, int, int]] = None,
                     samples: Optional[int] = None, sample_shading: Optional[str] = None) -> np.ndarray:
    """Render `scene` in float64 NumPy: (height, width, 3) float64 linear RGB in [0, 1].

    method ("flat" | "gouraud" | "phong"), model ("phong" | "blinn-phong") and renormalize override the
    scene's `[shading]` values; None keeps them. Uncovered pixels are `output.background`.
    crop: (x0, y0, width, height) in pixels of the full image: returns exactly
    `full[y0:y0 + height, x0:x0 + width]` of the full frame, (height, width, 3), with the full frame's
    projection, but rasterizes and shades only the pixels inside it (a 128x128 crop of a 1920x1080 frame is
    quick). Raises ValueError for a crop that is not inside the image or has no pixels.
    samples (1, 4, 16) and sample_shading ("sample" | "pixel") override `[output] samples` and `[shading]
    sample_shading`.
    """
    samples = scene.output.samples if samples is None else samples
    if samples != 1:
        if samples not in SAMPLE_POSITIONS:
            raise ValueError(f"samples: expected 1, 4 or 16, got {samples!r}")
        return render_sampled(scene, SAMPLE_POSITIONS[samples], method=method, model=model,
                              renormalize=renormalize, crop=crop,
                              sample_shading=sample_shading or scene.shading.sample_shading)
    return render_reference_frame(scene, method=method, model=model, renormalize=renormalize, crop=crop)[0]


def render_reference_frame(scene: Scene, *, method: Optional[str] = None, model: Optional[str] = None,
                           renormalize: Optional[bool] = None, crop: Optional[tuple[int, int, int, int]] = None
                           ) -> tuple[np.ndarray, Visibility]:
    """`render_reference`'s image and the visibility buffer it was shaded from, so that a test can hold the
    kernels' triangle ids and colours to the same fragments."""
    visibility = rasterize_reference(scene, crop=crop)
    return shade_reference(scene, visibility, method=method, model=model, renormalize=renormalize), visibility
