"""The reference renderer's lighting and shading: the contract's equations (`lighting`), and where flat,
Gouraud and Phong shading call them for the pixels of a visibility buffer (`shade_reference`)."""
from __future__ import annotations

from dataclasses import replace
from typing import Optional

import numpy as np

from clshade.errors import SceneError
from clshade.reference.geometry import _normalize_rows, _prepare, _Triangles
from clshade.reference.raster import Visibility
from clshade.scene import METHODS, MODELS, Light, Material, Scene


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


def _to_viewer(tris: _Triangles, p: np.ndarray, n: np.ndarray) -> np.ndarray:
    """The lighting's v at eye-relative points p with normals n: toward the eye (`_to_eye`), or for an
    orthographic camera, whose eye is at infinity, the same unit vector opposite the viewing direction at
    every point."""
    if tris.view.to_viewer is None:
        return _to_eye(p, n)
    return np.tile(tris.view.to_viewer, (len(p), 1))


def _interpolated_normals(tris: _Triangles, t: np.ndarray, b: np.ndarray, renormalize: bool) -> np.ndarray:
    """(N, 3) the vertex normals of triangles t (N,) blended with barycentrics b (N, 3), renormalized if asked;
    where the blend has zero length, the face normal of the triangle drawn."""
    n = np.einsum("nk,nkc->nc", b, tris.normals[t])
    length = np.linalg.norm(n, axis=-1, keepdims=True)
    if renormalize:
        n = np.divide(n, length, out=np.zeros_like(n), where=length > 0)
    # Zero-length interpolated normal: fall back to the face normal of the triangle drawn.
    return np.where(length > 0, n, tris.face_normals[t])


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
            face_n = tris.face_normals[used]
            per_tri = np.clip(lighting(centroid, face_n, _to_viewer(tris, centroid, face_n), material, lights,
                                       model), 0.0, 1.0)
            colours[here] = per_tri[np.searchsorted(used, t)]
        elif method == "gouraud":
            # Lit at the three vertices, clamped there (fixed-function GL), then interpolated.
            used = np.unique(t)
            corners_p = tris.positions[used].reshape(-1, 3)
            corners_n = tris.normals[used].reshape(-1, 3)
            corner_colour = np.clip(lighting(corners_p, corners_n, _to_viewer(tris, corners_p, corners_n), material,
                                             lights, model), 0.0, 1.0).reshape(-1, 3, 3)
            c = corner_colour[np.searchsorted(used, t)]                  # (N, 3 corners, 3 channels)
            colours[here] = np.clip(np.einsum("nk,nkc->nc", b, c), 0.0, 1.0)
        else:  # phong: interpolate position and normal, light per fragment
            p = np.einsum("nk,nkc->nc", b, tris.positions[t])
            n = _interpolated_normals(tris, t, b, renormalize)
            colours[here] = np.clip(lighting(p, n, _to_viewer(tris, p, n), material, lights, model), 0.0, 1.0)
    return pixels, colours


def shade_reference(scene: Scene, visibility: Visibility, *, method: Optional[str] = None,
                    model: Optional[str] = None, renormalize: Optional[bool] = None) -> np.ndarray:
    """The shading half of `render_reference`: the image of a visibility buffer that `rasterize_reference`
    made of this scene (or of a crop of it), (H, W, 3) float64. Rasterization depends only on the geometry,
    the camera, the size and the cull mode, so one visibility buffer serves every method, model, light and
    material (the tests shade one rasterization many ways)."""
    method, model, renormalize = _shading_options(scene, method, model, renormalize)
    return _image(scene, _prepare(scene), visibility, method, model, renormalize)


def _shading_options(scene: Scene, method: Optional[str], model: Optional[str],
                     renormalize: Optional[bool]) -> tuple[str, str, bool]:
    """(method, model, renormalize): the overrides given, else the scene's `[shading]` values; checked."""
    method = scene.shading.method if method is None else method
    model = scene.shading.model if model is None else model
    renormalize = scene.shading.renormalize if renormalize is None else renormalize
    if method not in METHODS:
        raise SceneError(f"{scene.name}: option method: expected one of {', '.join(METHODS)}, got {method!r}")
    if model not in MODELS:
        raise SceneError(f"{scene.name}: option model: expected one of {', '.join(MODELS)}, got {model!r}")
    return method, model, bool(renormalize)


def _image(scene: Scene, tris: _Triangles, visibility: Visibility, method: str, model: str,
           renormalize: bool) -> np.ndarray:
    """The (H, W, 3) float64 image of `visibility` shaded from `tris` (the scene's `_prepare`d triangles)."""
    height, width = visibility.triangle.shape
    image = np.empty((width * height, 3))
    image[:] = np.asarray(scene.output.background, dtype=np.float64)
    pixels, colours = _shade(tris, visibility, _eye_relative_lights(scene), method, model, renormalize)
    image[pixels] = colours
    return image.reshape(height, width, 3)
