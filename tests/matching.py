"""The kernels held to the float64 reference pixel by pixel: the same triangle at every pixel, and the same
colour wherever the triangles agree. SSIM is kept as a summary only: it passes images that are plainly wrong
(the ambient light x 1.1 scores 0.99996 on the torus scene).

Float32 window coordinates can flip which of two triangles wins a pixel whose depths or edge values are
within an ulp of each other; those pixels are counted, bounded (far under 0.1 % in practice) and excluded
from the colour check, and every other pixel must agree."""
from __future__ import annotations

from collections import OrderedDict
from typing import Optional

import numpy as np

from clshade import Renderer
from clshade.compare import FrameMatch, match_frames
from clshade.reference import rasterize_reference, shade_reference
from clshade.scene import Scene

# precise float32 kernels land within 1.1e-4 of the reference; the bar leaves room for other compilers while
# staying far under the smallest fault it must catch (a term x 1.1 moves a lit pixel by 1e-2 or more)
MAX_ABS = 2e-3
MAX_TIE_FRACTION = 1e-3   # of the covered pixels
MIN_SSIM = 0.999


def match_reference(renderer: Renderer, *, crop: Optional[tuple[int, int, int, int]] = None,
                    **options) -> FrameMatch:
    """Renders colour and triangle ids with `options` and compares both with the reference's; the renderer
    must draw `crop` of the scene (Renderer(scene, crop=crop)) when one is given."""
    image = renderer.render(**options)
    ids = renderer.triangle_ids(**options)
    # the frame's own options (cull among them) make the reference's scene
    scene = renderer.scene.with_options(**{k: v for k, v in options.items() if v is not None})
    reference, reference_ids = reference_frame(scene, crop)
    return match_frames(image, ids, reference, reference_ids)


_VISIBILITY: OrderedDict[tuple, tuple] = OrderedDict()


def reference_frame(scene: Scene, crop: Optional[tuple[int, int, int, int]] = None
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The reference's image and triangle ids. The NumPy rasterizer costs seconds where the kernels take
    milliseconds, and depends only on the geometry, camera, size and cull mode, so its visibility buffers are
    kept for the other methods, models, lights, materials and devices of a test module: keyed on everything it
    reads (the mesh arrays by identity, held by the entry so that no other array takes their id)."""
    geometry = tuple((mesh.positions, mesh.faces, mesh.vertex_normals) for mesh in scene.meshes)
    key = (scene.output, scene.camera, scene.shading.cull, crop,
           tuple((*map(id, arrays), mesh.matrix.tobytes()) for arrays, mesh in zip(geometry, scene.meshes)))
    if key not in _VISIBILITY:
        _VISIBILITY[key] = (rasterize_reference(scene, crop=crop), geometry)
        if len(_VISIBILITY) > 16:
            _VISIBILITY.popitem(last=False)
    _VISIBILITY.move_to_end(key)
    visibility = _VISIBILITY[key][0]
    return shade_reference(scene, visibility), visibility.triangle


def assert_matches_reference(renderer: Renderer, *, max_abs: float = MAX_ABS,
                             max_tie_fraction: float = MAX_TIE_FRACTION, min_ssim: float = MIN_SSIM,
                             crop: Optional[tuple[int, int, int, int]] = None, **options) -> FrameMatch:
    """Asserts the frame's ids and colours against the reference (see the module docstring); returns the
    numbers for further checks."""
    result = match_reference(renderer, crop=crop, **options)
    assert result.id_mismatches <= max_tie_fraction * max(result.covered, 1), result
    assert result.max_abs <= max_abs, result
    assert result.ssim >= min_ssim, result
    return result
