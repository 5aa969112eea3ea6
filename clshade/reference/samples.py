"""The reference renderer at several samples per pixel (the contract's "Samples"), and the ideal image.

A pixel's colour is the mean of its samples' colours, each clamped. With sample_shading "sample" every sample is
lit (supersampling, the definition); with "pixel" (multisampling) each triangle a pixel's samples show is lit
once, at the mean of those samples' positions: barycentrics times 1 / w are affine on screen, so their sum over
the samples, normalized, is the perspective-correct barycentrics there. The ideal image integrates each pixel's
area over a regular grid of IDEAL_GRID x IDEAL_GRID samples, supersampled: the accurate image that
bench/tradeoff.py and --min-ssim hold every variant to.
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from clshade.constants import SUBPIXEL
from clshade.reference.geometry import _prepare, _Triangles
from clshade.reference.raster import Visibility, _rasterize, _window, _Window
from clshade.reference.shading import _image, _shading_options
from clshade.scene import SAMPLE_SHADINGS, Scene

Position = tuple[float, float]   # in pixel units from the pixel's top-left corner

# the contract's sample positions
SAMPLE_POSITIONS: dict[int, tuple[Position, ...]] = {
    1: ((0.5, 0.5),),
    4: ((0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)),
    16: tuple(((i + 0.5) / 4, (j + 0.5) / 4) for j in range(4) for i in range(4)),
}
IDEAL_GRID = 8             # the ideal image's samples per pixel, each way
STRIP_SAMPLES = 1 << 20    # rendered in strips of rows of about this many samples: bounded memory


def grid_positions(n: int) -> tuple[Position, ...]:
    """A regular n x n grid over the pixel: ((i + 0.5) / n, (j + 0.5) / n), row by row."""
    return tuple(((i + 0.5) / n, (j + 0.5) / n) for j in range(n) for i in range(n))


def _offsets(positions: Sequence[Position]) -> np.ndarray:
    """(S, 2) int64 offsets in 1/256 px; positions must lie on that grid, inside the pixel."""
    grid = np.asarray(positions, dtype=np.float64) * SUBPIXEL
    offsets = np.round(grid).astype(np.int64)
    if grid.ndim != 2 or grid.shape[1] != 2 or np.any(grid != offsets) or np.any(offsets < 0) \
            or np.any(offsets >= SUBPIXEL):
        raise ValueError(f"sample positions must be in [0, 1) on the 1/{SUBPIXEL} grid, got {positions!r}")
    return offsets


def render_sampled(scene: Scene, positions: Sequence[Position], *, sample_shading: str = "sample",
                   method: Optional[str] = None, model: Optional[str] = None, renormalize: Optional[bool] = None,
                   crop: Optional[tuple[int, int, int, int]] = None) -> np.ndarray:
    """(H, W, 3) float64: each pixel the mean of its samples at `positions`, lit as sample_shading says.
    method, model, renormalize, crop: as for render_reference."""
    return _render_crops(scene, positions, [crop], sample_shading=sample_shading, method=method, model=model,
                         renormalize=renormalize)[0]


def _render_crops(scene: Scene, positions: Sequence[Position], crops: Sequence[Optional[tuple]], *,
                  sample_shading: str = "sample", method: Optional[str] = None, model: Optional[str] = None,
                  renormalize: Optional[bool] = None) -> list[np.ndarray]:
    """render_sampled's image of each of `crops`, the geometry prepared once for all of them."""
    if sample_shading not in SAMPLE_SHADINGS:
        raise ValueError(f"sample_shading: expected one of {', '.join(SAMPLE_SHADINGS)}, got {sample_shading!r}")
    method, model, renormalize = _shading_options(scene, method, model, renormalize)
    offsets = _offsets(positions)
    windows = [_window(scene, crop) for crop in crops]
    tris = _prepare(scene)
    return [_render_window(scene, tris, window, offsets, sample_shading, method, model, renormalize)
            for window in windows]


def _render_window(scene: Scene, tris: _Triangles, window: _Window, offsets: np.ndarray, sample_shading: str,
                   method: str, model: str, renormalize: bool) -> np.ndarray:
    image = np.empty((window.height, window.width, 3))
    rows = max(1, STRIP_SAMPLES // (window.width * len(offsets)))
    for top in range(0, window.height, rows):
        height = min(rows, window.height - top)
        strip = _window(scene, (window.x0, window.y0 + top, window.width, height))
        visibility = _rasterize(scene, tris, strip, offsets)
        if sample_shading == "pixel" and method != "flat":
            image[top:top + height] = _multisampled(scene, tris, visibility, len(offsets), method, model,
                                                    renormalize)
        else:
            colours = _image(scene, tris, visibility, method, model, renormalize)
            image[top:top + height] = colours.reshape(height, window.width, len(offsets), 3).mean(axis=2)
    return image


def _multisampled(scene: Scene, tris: _Triangles, visibility: Visibility, samples: int, method: str, model: str,
                  renormalize: bool) -> np.ndarray:
    """Each pixel's colour with each of its triangles (and the background) lit once and weighted by its share
    of the samples. The groups are numbered by their first sample, so that group g of a pixel is lit from
    "sample" g of a visibility buffer of the groups."""
    height = visibility.triangle.shape[0]
    triangle = visibility.triangle.reshape(-1, samples)
    undivided = (visibility.barycentrics * visibility.inverse_w[..., None]).reshape(-1, samples, 3)
    first = (triangle[:, :, None] == triangle[:, None, :]).argmax(axis=2)          # each sample's group
    member = (first[:, None, :] == np.arange(samples)[None, :, None]).astype(np.float64)   # (N, group, sample)
    share = member.sum(axis=2) / samples
    sums = np.einsum("ngs,nsc->ngc", member, undivided)
    total = sums.sum(axis=2)
    lit = (share > 0) & (triangle >= 0)
    barycentrics = np.where(lit[..., None], sums / np.where(lit, total, 1.0)[..., None], 0.0)
    groups = Visibility(np.where(share > 0, triangle, -1).reshape(height, -1), barycentrics.reshape(height, -1, 3),
                        visibility.depth, total.reshape(height, -1))
    colours = _image(scene, tris, groups, method, model, renormalize).reshape(-1, samples, 3)
    return (colours * share[..., None]).sum(axis=1).reshape(height, -1, 3)


def render_ideal(scene: Scene, *, grid: int = IDEAL_GRID, method: Optional[str] = None,
                 model: Optional[str] = None, renormalize: Optional[bool] = None,
                 crop: Optional[tuple[int, int, int, int]] = None) -> np.ndarray:
    """The ideal image: each pixel's area integrated over a grid x grid regular grid of samples, every one lit
    (by default in Phong shading, renormalized, as the accurate image is)."""
    return render_ideal_crops(scene, [crop], grid=grid, method=method, model=model, renormalize=renormalize)[0]


def render_ideal_crops(scene: Scene, crops: Sequence[Optional[tuple[int, int, int, int]]], *,
                       grid: int = IDEAL_GRID, method: Optional[str] = None, model: Optional[str] = None,
                       renormalize: Optional[bool] = None) -> list[np.ndarray]:
    """render_ideal's image of each of `crops`, the geometry prepared once (--min-ssim's tiles)."""
    return _render_crops(scene, grid_positions(grid), crops, method=method, model=model, renormalize=renormalize)
