"""The reference renderer's per-pixel outputs (the contract's "Outputs"), in float64, all from one visibility
buffer: the colour as `shade_reference` makes it, and the depth, normal, position, ids, barycentrics and mask of
the visible fragment at each pixel centre."""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from clshade.errors import UsageError
from clshade.outputs import OUTPUTS   # the contract's names: a vocabulary the reference shares, not an implementation
from clshade.reference.geometry import _prepare, _Triangles
from clshade.reference.raster import Visibility, _rasterize, _window
from clshade.reference.shading import _image, _interpolated_normals, _shading_options
from clshade.scene import Scene


def render_reference_outputs(scene: Scene, outputs: Sequence[str], *, method: Optional[str] = None,
                             model: Optional[str] = None, renormalize: Optional[bool] = None,
                             crop: Optional[tuple[int, int, int, int]] = None) -> dict[str, np.ndarray]:
    """The per-pixel `outputs` of `scene` in float64 NumPy, {name: array}, names among `OUTPUTS`:

    - color: (H, W, 3) float64, exactly `render_reference`'s image;
    - depth: (H, W) float64, distance from the eye along the viewing axis (eye-space -z, OpenCV's Xc.z), the
      perspective-correct blend of the triangle's vertex depths (not window z); +inf where no triangle;
    - normal: (H, W, 3) float64 world-space unit normal: the face normal for method "flat", else the blend of
      the vertex normals, always renormalized (`renormalize` does not apply), the face normal where the blend
      has zero length; 0 where no triangle;
    - position: (H, W, 3) float64 world-space point (the eye-relative blend, plus the eye); 0 where none;
    - triangle_id, mesh_id: (H, W) int32, the triangle's index across meshes and its mesh's index; -1 where none;
    - barycentrics: (H, W, 3) float64, the visibility buffer's, in the original triangle's vertex order; 0 where
      none;
    - mask: (H, W) bool, a triangle covers the pixel centre.

    method, model and renormalize override the scene's `[shading]` values (None keeps them): method is used
    by color and normal, model and renormalize by color only. crop: (x0, y0, width, height) as for
    `render_reference` (H, W are then the crop's). The scene is rasterized once, whatever is asked for.
    Raises UsageError for an unknown output name.
    """
    names = tuple(outputs)
    unknown = [name for name in names if name not in OUTPUTS]
    if unknown:
        raise UsageError(f"unknown output {unknown[0]!r}: expected some of {', '.join(OUTPUTS)}")
    method, model, renormalize = _shading_options(scene, method, model, renormalize)
    window = _window(scene, crop)
    tris = _prepare(scene)
    visibility = _rasterize(scene, tris, window)      # what rasterize_reference does, sharing `tris`
    result = {}
    for name in names:
        if name not in result:
            result[name] = _output(name, scene, tris, visibility, method, model, renormalize)
    return result


def _output(name: str, scene: Scene, tris: _Triangles, vis: Visibility, method: str, model: str,
            renormalize: bool) -> np.ndarray:
    """One output (see `render_reference_outputs`)."""
    if name == "color":
        return _image(scene, tris, vis, method, model, renormalize)
    height, width = vis.triangle.shape
    covered = vis.triangle >= 0
    if name == "mask":
        return covered.copy()
    if name == "triangle_id":
        return vis.triangle.astype(np.int32)
    if name == "mesh_id":
        mesh = np.full((height, width), -1, dtype=np.int32)
        mesh[covered] = tris.material[vis.triangle[covered]]     # a triangle's material index is its mesh's
        return mesh
    if name == "barycentrics":
        return np.where(covered[..., None], vis.barycentrics, 0.0)
    t = vis.triangle[covered]
    b = vis.barycentrics[covered]
    if name == "depth":
        depth = np.full((height, width), np.inf)
        depth[covered] = np.einsum("nk,nk->n", b, tris.depths[t])
        return depth
    out = np.zeros((height, width, 3))
    if name == "position":
        eye = np.asarray(scene.camera.eye, dtype=np.float64)
        out[covered] = np.einsum("nk,nkc->nc", b, tris.positions[t]) + eye
    elif method == "flat":                                        # name == "normal"
        out[covered] = tris.face_normals[t]
    else:
        out[covered] = _interpolated_normals(tris, t, b, renormalize=True)
    return out
