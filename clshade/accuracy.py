"""A variant's SSIM against the ideal image of the whole frame, from the ideal image of a few tiles of it.

The ideal image (clshade.reference.render_ideal: the float64 reference integrated over each pixel) of a 1920x1080
frame of a scanned mesh takes minutes; of a tile, a fraction of a second. SSIM is the mean over the frame
(less a border of SSIM_WINDOW // 2 pixels) of each pixel's similarity, which depends only on the 7 x 7 window
around it. So the frame's SSIM is 1 minus the mean of its pixels' deficits (1 - their similarity), and a tile's
deficits are computed exactly from the tile with a margin of 3 pixels. A pixel whose window holds no geometry
shows the background in the frame and in the ideal image alike: its deficit is that of two uniform windows, the
frame's background colour (rounded, in an 8-bit frame) against the scene's. Geometry is where the proxy (below)
or the one-sample frame shows a triangle, widened by one pixel.

- Where the pixels near geometry, with their margin, fit one window of PROBE_PIXELS, its ideal image is drawn
  whole: the estimate is the frame's SSIM, exactly.
- Else the estimate has two parts. A proxy of the ideal image, the accurate path's frame at 16 samples, is drawn
  whole, and each variant's deficits against it are computed on every pixel near geometry: this part holds what
  the variant gets wrong everywhere (Gouraud's and flat shading's highlights, skipped renormalization, its own
  stair steps) exactly. What is left, each pixel's deficit against the ideal image less its deficit against the
  proxy, is nonzero only where the proxy differs from the ideal image, mostly on silhouettes and creases, and is
  estimated from PROBE_TILES tiles of TILE x TILE pixels (each with its margin). A tile is drawn with probability
  proportional to its edge measure (how far the proxy is from the one-sample frame there: where the steps are)
  plus an even share, FLOOR of the whole, over its pixels near geometry, so that every such tile can be drawn;
  systematically along the rows of tiles (spread over the frame, the same tiles on every run; a tile may be drawn
  twice). The tiles' sum is the Hansen-Hurwitz estimate, with its standard error.
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from clshade.compare import SSIM_WINDOW, as_unit_float, compare
from clshade.errors import UsageError
from clshade.reference import render_ideal_crops
from clshade.scene import SAMPLE_COUNTS, Scene

if TYPE_CHECKING:
    from clshade.renderer import Renderer

TILE = 8              # px: a probed tile's side (a 14 x 14 window with its margins)
PROBE_PIXELS = 8192   # px: the largest window of geometry and margin whose ideal image is drawn whole (exact)
PROBE_TILES = 12      # tiles drawn where the geometry does not fit PROBE_PIXELS
FLOOR = 0.1           # of the draw probability, spread evenly over the pixels near geometry
MARGIN = SSIM_WINDOW // 2
SSIM_C1, SSIM_C2 = 0.01 ** 2, 0.03 ** 2   # scikit-image's constants, data_range 1
MAX_THREADS = 8       # bands of rows of the SSIM map against the proxy


@dataclass(frozen=True)
class Estimate:
    ssim: float       # of the whole frame against its ideal image
    error: float      # standard error of the estimate; 0 where one window held the geometry (exact)

    def __str__(self) -> str:
        return f"{self.ssim:.5f}" + (f" +- {self.error:.5f}" if self.error else "")


@dataclass(frozen=True)
class _Tile:
    window: tuple[int, int, int, int]   # (x0, y0, width, height): the tile and its margin, inside the frame
    near: np.ndarray                    # (height, width) bool over the window: the tile's pixels near geometry
    share: float = 1.0                  # its probability of being drawn, where tiles are drawn


class AccuracyProbe:
    """The ideal image of the frame's probed window or tiles, drawn once; `estimate(image)` for each variant's frame.
    triangle_ids and accurate: the frame's (H, W) ids and its image in the accurate path, proxy: that path's frame
    at 16 samples; method and renormalize: the ideal image's (the accurate path's) shading."""

    def __init__(self, scene: Scene, triangle_ids: np.ndarray, accurate: np.ndarray, proxy: np.ndarray, *,
                 method: str = "phong", renormalize: bool = True):
        self.width, self.height = scene.output.width, scene.output.height
        self.background = np.asarray(scene.output.background, dtype=np.float64)
        self.domain = max(0, self.width - 2 * MARGIN) * max(0, self.height - 2 * MARGIN)   # pixels SSIM averages
        proxy = np.asarray(proxy, dtype=np.float32)
        shows = (np.asarray(triangle_ids) >= 0) | (proxy != np.float32(self.background)).any(axis=-1)
        inside = np.zeros(shows.shape, dtype=bool)
        inside[MARGIN:self.height - MARGIN, MARGIN:self.width - MARGIN] = True
        self.near = _near_geometry(shows) & inside
        far = ~self.near & inside
        first = int(np.argmax(far))                                     # the first True, without listing them all
        self.far_pixel = np.unravel_index(first, far.shape) if far.flat[first] else None   # the frame's background
        rows, cols = np.nonzero(self.near)
        self.proxy, self.box = None, None
        if min(self.width, self.height) < SSIM_WINDOW:                  # SSIM's window shrinks: the whole frame
            self.tiles, self.exhaustive = [_Tile((0, 0, self.width, self.height), inside)], True
        elif len(rows) == 0:                                            # nothing but background
            self.tiles, self.exhaustive = [], True
        elif ((cols.max() - cols.min() + 1 + 2 * MARGIN) * (rows.max() - rows.min() + 1 + 2 * MARGIN)
              <= PROBE_PIXELS):                                         # one window holds all geometry and margin
            x0, y0, x1, y1 = cols.min() - MARGIN, rows.min() - MARGIN, cols.max() + MARGIN + 1, rows.max() + MARGIN + 1
            self.tiles, self.exhaustive = [_Tile((x0, y0, x1 - x0, y1 - y0), self.near[y0:y1, x0:x1])], True
        else:
            tiles = self._tiles(np.abs(proxy - np.asarray(accurate, dtype=np.float32)).mean(axis=-1))
            self.tiles, self.exhaustive = _systematic(tiles, PROBE_TILES), False
            corners = np.array([(x, y, x + w, y + h) for x, y, w, h in (t.window for t in tiles)])
            self.box = (*corners[:, :2].min(axis=0), *corners[:, 2:].max(axis=0))   # every tile's window
            self.proxy = _SimilarityMap(proxy[self.box[1]:self.box[3], self.box[0]:self.box[2]])
        self.ideal = render_ideal_crops(scene, [tile.window for tile in self.tiles], method=method,
                                        renormalize=renormalize)

    @classmethod
    def of(cls, renderer: "Renderer", accurate: dict) -> "AccuracyProbe":
        """The probe of renderer's frame: `accurate` holds the ideal image's options (method, renormalize...), the
        accurate path that draws the one-sample frame and, at 16 samples, the proxy."""
        return cls(renderer.scene, renderer.triangle_ids(), renderer.render(**accurate),
                   renderer.render(**{**accurate, "samples": SAMPLE_COUNTS[-1]}), method=accurate["method"],
                   renormalize=accurate["renormalize"])

    @property
    def pixels(self) -> int:
        """Of the ideal image drawn."""
        return sum(tile.window[2] * tile.window[3] for tile in self.tiles)

    def _tiles(self, edges: np.ndarray) -> list[_Tile]:
        """Every tile with pixels near geometry, each with its share of the draw."""
        windows, masks, measures, counts = [], [], [], []
        starts_y, starts_x = np.arange(MARGIN, self.height - MARGIN, TILE), np.arange(MARGIN, self.width - MARGIN, TILE)
        # which tiles hold a pixel near geometry, for all at once: a 1080p frame has 32k tiles, most of them empty
        inner = self.near[MARGIN:self.height - MARGIN, MARGIN:self.width - MARGIN]
        occupied = np.logical_or.reduceat(np.logical_or.reduceat(inner, starts_y - MARGIN, axis=0),
                                          starts_x - MARGIN, axis=1)
        for row, col in zip(*np.nonzero(occupied)):                      # row by row, as the tiles' order
            y, x = int(starts_y[row]), int(starts_x[col])
            w, h = min(TILE, self.width - MARGIN - x), min(TILE, self.height - MARGIN - y)
            near = self.near[y:y + h, x:x + w]
            mask = np.zeros((h + 2 * MARGIN, w + 2 * MARGIN), dtype=bool)
            mask[MARGIN:MARGIN + h, MARGIN:MARGIN + w] = near
            windows.append((x - MARGIN, y - MARGIN, w + 2 * MARGIN, h + 2 * MARGIN))
            masks.append(mask)
            measures.append(float(edges[y:y + h, x:x + w][near].sum()))
            counts.append(int(near.sum()))
        measures, counts = np.asarray(measures), np.asarray(counts, dtype=np.float64)
        floor = counts / counts.sum()
        shares = floor if measures.sum() == 0 else (1.0 - FLOOR) * measures / measures.sum() + FLOOR * floor
        return [_Tile(window, mask, float(share)) for window, mask, share in zip(windows, masks, shares)]

    def estimate(self, image: np.ndarray) -> Estimate:
        """The SSIM of `image` (the whole frame, float or 8-bit) against the frame's ideal image."""
        from skimage.metrics import structural_similarity

        # each region in [0, 1] floats as it is read, not the whole frame at once: at 1920x1080 that conversion
        # was a good part of an estimate's time, and the tiles and the proxy's box read less than the frame
        image = np.asarray(image)
        if image.shape[:2] != (self.height, self.width):
            raise UsageError(f"expected a {self.width}x{self.height} frame, got the shape {image.shape}")
        if min(self.width, self.height) < SSIM_WINDOW:
            return Estimate(compare(image, self.ideal[0]).ssim, 0.0)
        deficits = []
        for tile, ideal in zip(self.tiles, self.ideal):
            x0, y0, w, h = tile.window
            _, similarity = structural_similarity(as_unit_float(image[y0:y0 + h, x0:x0 + w]), ideal, data_range=1.0,
                                                  channel_axis=-1, win_size=SSIM_WINDOW, full=True)
            deficits.append(float((1.0 - similarity[tile.near].mean(axis=-1)).sum()))
        far = (self.domain - int(self.near.sum())) * self._background_deficit(image)
        if self.exhaustive:
            return Estimate(1.0 - (sum(deficits) + far) / self.domain, 0.0)
        x0, y0, x1, y1 = self.box
        box = image[y0:y1, x0:x1]
        # the map works in float32: a float32 frame goes in as it is, which its float64 copy would give again
        against_proxy = 1.0 - self.proxy(box if box.dtype == np.float32 else as_unit_float(box))
        left = []   # each drawn tile's deficits against the ideal image less those against the proxy, / its share
        for tile, deficit in zip(self.tiles, deficits):
            tx, ty, w, h = tile.window
            proxy_part = against_proxy[ty - y0:ty - y0 + h, tx - x0:tx - x0 + w][tile.near]
            left.append((deficit - float(proxy_part.sum(dtype=np.float64))) / tile.share)
        left = np.asarray(left)
        total = far + float(against_proxy[self.near[y0:y1, x0:x1]].sum(dtype=np.float64)) + float(left.mean())
        return Estimate(1.0 - total / self.domain, float(np.sqrt(left.var(ddof=1) / len(left))) / self.domain)

    def _background_deficit(self, image: np.ndarray) -> float:
        """1 - the similarity of two uniform windows: the frame's background against the scene's."""
        from skimage.metrics import structural_similarity

        if self.far_pixel is None:
            return 0.0
        y, x = self.far_pixel
        shown = np.broadcast_to(as_unit_float(image[y:y + 1, x:x + 1])[0, 0], (SSIM_WINDOW, SSIM_WINDOW, 3))
        exact = np.broadcast_to(self.background, (SSIM_WINDOW, SSIM_WINDOW, 3))
        return 1.0 - float(structural_similarity(shown, exact, data_range=1.0, channel_axis=-1,
                                                 win_size=SSIM_WINDOW))


class _SimilarityMap:
    """SSIM maps against one image (scikit-image's: 7 x 7 uniform window, sample covariances, data_range 1, the
    mean over the channels), valid MARGIN pixels inside the edges, within 1e-6 of structural_similarity(full=True)
    per pixel. Each variant's estimate needs one over a 1080p frame's geometry, so: in float32, the fixed image's
    local means and variances computed once, and in bands of rows on threads (SciPy's filters and NumPy's
    arithmetic release the GIL)."""

    def __init__(self, fixed: np.ndarray):
        self.fixed = np.moveaxis(np.asarray(fixed, dtype=np.float32), -1, 0)
        height = self.fixed.shape[1]
        count = max(1, min(os.cpu_count() or 1, MAX_THREADS, height // (8 * SSIM_WINDOW)))
        cores = [height * k // count for k in range(count + 1)]
        # each band: the rows it gives (core) and those it reads, MARGIN more on each side
        self.bands = [(max(0, lo - MARGIN), min(height, hi + MARGIN), lo, hi) for lo, hi in zip(cores, cores[1:])]
        self.moments = self._each_band(lambda k: _box(np.stack([self._rows(self.fixed, k),
                                                                self._rows(self.fixed, k) ** 2])))

    def __call__(self, image: np.ndarray) -> np.ndarray:
        image = np.moveaxis(np.asarray(image, dtype=np.float32), -1, 0)
        return np.concatenate(self._each_band(lambda k: self._band(image, k)))

    def _rows(self, image: np.ndarray, k: int) -> np.ndarray:
        """The rows band k reads of a (channel, row, column) image."""
        return image[:, self.bands[k][0]:self.bands[k][1]]

    def _band(self, image: np.ndarray, k: int) -> np.ndarray:
        lo, _, core_lo, core_hi = self.bands[k]
        a, mean_b, bb = self._rows(image, k), *self.moments[k]
        mean_a, aa, ab = _box(np.stack([a, a * a, a * self._rows(self.fixed, k)]))
        unbiased = np.float32(SSIM_WINDOW ** 2 / (SSIM_WINDOW ** 2 - 1))
        var_a, var_b, cov = (unbiased * (aa - mean_a * mean_a), unbiased * (bb - mean_b * mean_b),
                             unbiased * (ab - mean_a * mean_b))
        c1, c2 = np.float32(SSIM_C1), np.float32(SSIM_C2)
        similarity = ((2 * mean_a * mean_b + c1) * (2 * cov + c2)
                      / ((mean_a * mean_a + mean_b * mean_b + c1) * (var_a + var_b + c2))).mean(axis=0)
        return similarity[core_lo - lo:core_hi - lo]

    def _each_band(self, work) -> list:
        """work(k) for each band k, in order."""
        if len(self.bands) == 1:
            return [work(0)]
        with ThreadPoolExecutor(len(self.bands)) as pool:
            return list(pool.map(work, range(len(self.bands))))


def _box(stack: np.ndarray) -> np.ndarray:
    """The mean of each SSIM_WINDOW x SSIM_WINDOW window over the last two axes, edges reflected as scikit-image's."""
    from scipy.ndimage import uniform_filter1d

    return uniform_filter1d(uniform_filter1d(stack, SSIM_WINDOW, axis=-1, mode="reflect"), SSIM_WINDOW, axis=-2,
                            mode="reflect")


def _systematic(tiles: list[_Tile], count: int) -> list[_Tile]:
    """`count` of `tiles`, each drawn with its share: the tiles under `count` evenly spaced points of the shares'
    running sum (a tile may be drawn twice, and then counts twice)."""
    running = np.cumsum([tile.share for tile in tiles])
    points = (np.arange(count) + 0.5) * running[-1] / count
    return [tiles[min(k, len(tiles) - 1)] for k in np.searchsorted(running, points, side="right")]


def _near_geometry(shows: np.ndarray) -> np.ndarray:
    """(H, W) bool: pixels within MARGIN + 1 of a pixel that shows a triangle (`shows`)."""
    reach = MARGIN + 1
    padded = np.pad(shows, reach)
    table = np.pad(padded.cumsum(0).cumsum(1), ((1, 0), (1, 0)))   # summed-area table: any shown in the square
    side = 2 * reach + 1
    height, width = shows.shape
    counts = (table[side:side + height, side:side + width] - table[:height, side:side + width]
              - table[side:side + height, :width] + table[:height, :width])
    return counts > 0
