"""The float64 NumPy reference renderer: the oracle the OpenCL pipeline is tested against.

Written for clarity, not speed, and sharing nothing with the kernels: its own camera matrices, near-plane and
guard-band clipping, integer rasterizer with the top-left rule, depth test, and one lighting function that
flat, Gouraud and Phong shading all call (they differ in *where* they light, never in *how*).

The stages, in the order `render_reference` runs them:

1. `_prepare`: every triangle of every mesh to eye-relative world space (float64, eye subtracted first so a
   scene far from the origin is as precise as one at it), normals by the inverse transpose, clip coordinates.
2. `_clip_polygon`: Sutherland-Hodgman against the near plane (z >= -w) and a guard band far outside the image
   (so snapped integer coordinates stay well inside int64); each polygon vertex carries its barycentrics in
   the original triangle, so every attribute is interpolated from the original three vertices.
3. `_rasterize_triangle`: window coordinates snapped to 1/256 pixel, integer edge functions, top-left rule,
   perspective-correct barycentrics, window depth; only for the pixels of the `_Window` asked for (the whole
   image, or a `crop` of it, always with the full image's projection).
4. `rasterize_reference`: depth test (nearest window z; lower triangle index wins exact ties) into a
   visibility buffer of triangle ids and barycentrics.
5. `_shade`: lighting per triangle (flat), per vertex (Gouraud) or per fragment (Phong) with `lighting`.
"""
from __future__ import annotations

from dataclasses import replace
from typing import Optional

import numpy as np

from clshade.errors import SceneError
from clshade.reference.geometry import _normalize_rows, _prepare, _Triangles, look_at, look_at_rotation, perspective
from clshade.reference.raster import Visibility, coverage_reference, rasterize_reference
from clshade.scene import METHODS, MODELS, Light, Material, Scene

__all__ = ["Visibility", "coverage_reference", "lighting", "look_at", "look_at_rotation", "perspective",
           "rasterize_reference", "render_reference", "render_reference_frame", "shade_reference"]


# --------------------------------------------------------------------------------------------------------
# Lighting


def lighting(p: np.ndarray, n: np.ndarray, v: np.ndarray, material: Material, lights, model: str) -> np.ndarray:
    """The spec's equations, summed over the lights, per colour channel; NOT clamped.

    p: (N, 3) surface points relative to the eye; n: (N, 3) normals (unit, or as interpolated when not
    renormalized); v: (N, 3) unit vectors from the point to the eye; lights: `Light`s whose positions are
    already eye-relative; model: "phong" | "blinn-phong". Returns (N, 3) float64.
    """
    ka, kd, ks = (np.asarray(k, dtype=np.float64) for k in (material.ka, material.kd, material.ks))
    total = np.zeros((len(p), 3))
    for light in lights:
        if light.type == "ambient":
            total += ka * np.asarray(light.color, dtype=np.float64)
            continue
        if light.type == "point":
            to_light = np.asarray(light.position, dtype=np.float64) - p
            d = np.linalg.norm(to_light, axis=-1)
            # Light on the surface point (d = 0): no direction, so it contributes nothing (att = 0 there).
            lit = d > 0
            l = np.divide(to_light, d[:, None], out=np.zeros_like(to_light), where=lit[:, None])
            a, b, c = light.attenuation
            # kept finite as the kernels keep it: with a = 0 and d -> 0 the denominator underflows, and an
            # infinite attenuation would make a zero term NaN
            denominator = np.where(lit, a + b * d + c * d * d, 1.0)
            att = np.where(lit, 1.0 / np.maximum(denominator, 1.0 / np.finfo(np.float64).max), 0.0)
        else:  # directional: direction points toward the light, no attenuation
            direction = np.asarray(light.direction, dtype=np.float64)
            l = np.broadcast_to(direction / np.linalg.norm(direction), p.shape)
            att = np.ones(len(p))
        l_dot_n = np.einsum("ij,ij->i", l, n)
        diffuse = kd * np.maximum(l_dot_n, 0.0)[:, None] * np.asarray(light.diffuse, dtype=np.float64)
        if model == "phong":
            r = 2.0 * l_dot_n[:, None] * n - l
            base = np.maximum(np.einsum("ij,ij->i", r, v), 0.0)
            power = base ** material.shininess            # 0 ** 0 == 1: alpha = 0 gives power 1
        else:  # blinn-phong
            l_plus_v = l + v
            length = np.linalg.norm(l_plus_v, axis=-1)
            h = np.divide(l_plus_v, length[:, None], out=np.zeros_like(l_plus_v), where=length[:, None] > 0)
            power = np.maximum(np.einsum("ij,ij->i", n, h), 0.0) ** material.blinn_shininess
            power = np.where(length > 0, power, 0.0)      # |l + v| = 0: no half vector, no highlight
        power = np.where(l_dot_n > 0, power, 0.0)         # light behind the surface: no highlight
        specular = ks * power[:, None] * np.asarray(light.specular, dtype=np.float64)
        total += att[:, None] * (diffuse + specular)
    return total


def _eye_relative_lights(scene: Scene) -> tuple[Light, ...]:
    """The scene's lights with point-light positions relative to the eye (as the geometry is)."""
    eye = np.asarray(scene.camera.eye, dtype=np.float64)
    return tuple(replace(light, position=tuple(np.asarray(light.position, dtype=np.float64) - eye))
                 if light.type == "point" else light for light in scene.lights)


def _to_eye(p: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Unit vectors from eye-relative points toward the eye (the origin). A point at the eye itself has no view
    direction: it takes its normal's (the contract leaves it open; the kernels do the same)."""
    v = _normalize_rows(-p)
    at_eye = ~np.any(v != 0.0, axis=-1)
    v[at_eye] = n[at_eye]
    return v


def _shade(tris: _Triangles, vis: Visibility, lights, method: str, model: str,
           renormalize: bool) -> tuple[np.ndarray, np.ndarray]:
    """Colours of the covered pixels: (flat pixel indices (N,), colours (N, 3) clamped to [0, 1])."""
    triangle = vis.triangle.ravel()
    pixels = np.flatnonzero(triangle >= 0)
    colours = np.zeros((len(pixels), 3))
    if len(pixels) == 0:
        return pixels, colours
    tri_of_pixel = triangle[pixels]
    bary = vis.barycentrics.reshape(-1, 3)[pixels]
    for m, material in enumerate(tris.materials):
        here = tris.material[tri_of_pixel] == m
        if not here.any():
            continue
        t = tri_of_pixel[here]
        b = bary[here]
        if method == "flat":
            # One colour per triangle: lit at its own (unclipped) centroid with its face normal.
            used = np.unique(t)
            centroid = tris.positions[used].mean(axis=1)
            per_tri = np.clip(lighting(centroid, tris.face_normals[used], _to_eye(centroid, tris.face_normals[used]), material,
                                       lights, model), 0.0, 1.0)
            colours[here] = per_tri[np.searchsorted(used, t)]
        elif method == "gouraud":
            # Lit at the three vertices, clamped there (fixed-function GL), then interpolated.
            used = np.unique(t)
            corners_p = tris.positions[used].reshape(-1, 3)
            corners_n = tris.normals[used].reshape(-1, 3)
            corner_colour = np.clip(lighting(corners_p, corners_n, _to_eye(corners_p, corners_n), material, lights,
                                             model), 0.0, 1.0).reshape(-1, 3, 3)
            c = corner_colour[np.searchsorted(used, t)]                  # (N, 3 corners, 3 channels)
            colours[here] = np.clip(np.einsum("nk,nkc->nc", b, c), 0.0, 1.0)
        else:  # phong: interpolate position and normal, light per fragment
            p = np.einsum("nk,nkc->nc", b, tris.positions[t])
            n = np.einsum("nk,nkc->nc", b, tris.normals[t])
            length = np.linalg.norm(n, axis=-1, keepdims=True)
            if renormalize:
                n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
            # Zero-length interpolated normal: fall back to the face normal of the triangle drawn.
            n = np.where(length > 0, n, tris.face_normals[t])
            colours[here] = np.clip(lighting(p, n, _to_eye(p, n), material, lights, model), 0.0, 1.0)
    return pixels, colours


def render_reference(scene: Scene, *, method: Optional[str] = None, model: Optional[str] = None,
                     renormalize: Optional[bool] = None,
                     crop: Optional[tuple[int, int, int, int]] = None) -> np.ndarray:
    """Render `scene` in float64 NumPy: (height, width, 3) float64 linear RGB in [0, 1].

    method ("flat" | "gouraud" | "phong"), model ("phong" | "blinn-phong") and renormalize override the
    scene's `[shading]` values; None keeps them. Uncovered pixels are `output.background`.
    crop: (x0, y0, width, height) in pixels of the full image: returns exactly
    `full[y0:y0 + height, x0:x0 + width]` of the full frame, (height, width, 3), with the full frame's
    projection, but rasterizes and shades only the pixels inside it (a 128x128 crop of a 1920x1080 frame is
    quick). Raises ValueError for a crop that is not inside the image or has no pixels.
    """
    return render_reference_frame(scene, method=method, model=model, renormalize=renormalize, crop=crop)[0]


def render_reference_frame(scene: Scene, *, method: Optional[str] = None, model: Optional[str] = None,
                           renormalize: Optional[bool] = None, crop: Optional[tuple[int, int, int, int]] = None
                           ) -> tuple[np.ndarray, Visibility]:
    """`render_reference`'s image and the visibility buffer it was shaded from, so that a test can hold the
    kernels' triangle ids and colours to the same fragments."""
    visibility = rasterize_reference(scene, crop=crop)
    return shade_reference(scene, visibility, method=method, model=model, renormalize=renormalize), visibility


def shade_reference(scene: Scene, visibility: Visibility, *, method: Optional[str] = None,
                    model: Optional[str] = None, renormalize: Optional[bool] = None) -> np.ndarray:
    """The shading half of `render_reference`: the image of a visibility buffer that `rasterize_reference`
    made of this scene (or of a crop of it), (H, W, 3) float64. Rasterization depends only on the geometry,
    the camera, the size and the cull mode, so one visibility buffer serves every method, model, light and
    material (the tests shade one rasterization many ways)."""
    method = scene.shading.method if method is None else method
    model = scene.shading.model if model is None else model
    renormalize = scene.shading.renormalize if renormalize is None else renormalize
    if method not in METHODS:
        raise SceneError(f"{scene.name}: option method: expected one of {', '.join(METHODS)}, got {method!r}")
    if model not in MODELS:
        raise SceneError(f"{scene.name}: option model: expected one of {', '.join(MODELS)}, got {model!r}")
    height, width = visibility.triangle.shape
    image = np.empty((width * height, 3))
    image[:] = np.asarray(scene.output.background, dtype=np.float64)
    pixels, colours = _shade(_prepare(scene), visibility, _eye_relative_lights(scene), method, model,
                             bool(renormalize))
    image[pixels] = colours
    return image.reshape(height, width, 3)
