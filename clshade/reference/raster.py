"""The reference renderer's rasterization: near-plane and guard-band clipping, snapping to 1/256 pixel, integer
edge functions with the top-left rule, perspective-correct barycentrics, the depth test."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Optional

import numpy as np

# the contract's grid and guard band, shared with the kernels: clipped to GUARD_PX, snapped coordinates stay
# below 2^29 grid units, so the edge functions stay below 2^60 in int64
from clshade.constants import GUARD_PX, SUBPIXEL
from clshade.scene import Scene
from clshade.scenefile import validate_crop

from clshade.reference.geometry import _prepare, _Triangles

CHUNK_PIXELS = 1 << 20    # rasterize big bounding boxes in row chunks of about this many samples
CENTER = np.array([[SUBPIXEL // 2, SUBPIXEL // 2]], dtype=np.int64)   # a pixel's one sample: its centre


# --------------------------------------------------------------------------------------------------------
# Clipping


def _clip_planes(width: int, height: int) -> list[np.ndarray]:
    """Clip-space planes as 4-vectors c with "inside" meaning c . (x, y, z, w) >= 0.

    The near plane (z >= -w) is the one the spec asks for. The four guard-band planes lie 2^20 px from the
    image centre, far outside any image (<= 16384 px): no pixel centre lies on them, so they change no
    coverage; they only keep snapped coordinates small enough for exact int64 edge functions.
    """
    gx = 2.0 * GUARD_PX / width      # NDC half-width of the guard band in x
    gy = 2.0 * GUARD_PX / height
    return [
        np.array([0.0, 0.0, 1.0, 1.0]),     # near: z + w >= 0
        np.array([-1.0, 0.0, 0.0, gx]),     # x <= gx w
        np.array([1.0, 0.0, 0.0, gx]),      # x >= -gx w
        np.array([0.0, -1.0, 0.0, gy]),     # y <= gy w
        np.array([0.0, 1.0, 0.0, gy]),      # y >= -gy w
    ]


def _clip_polygon(clip: np.ndarray, planes: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Clip a triangle (3, 4 clip coords) against `planes` (Sutherland-Hodgman).

    Returns (vertices (K, 4), barycentrics (K, 3) in the original triangle), K = 0 or >= 3, in the
    triangle's own winding order. A new vertex is always computed from the inside endpoint toward the outside
    one, so the two triangles sharing an edge produce the bit-identical vertex on it (no crack, no overlap).
    """
    vertices = list(clip)
    barys = list(np.eye(3))
    for plane in planes:
        if not vertices:
            break
        distances = [float(plane @ v) for v in vertices]
        if min(distances) >= 0.0:
            continue                              # wholly inside this plane: nothing to do
        out_v, out_b = [], []
        for k in range(len(vertices)):
            a, b = k, (k + 1) % len(vertices)
            da, db = distances[a], distances[b]
            if da >= 0.0:
                out_v.append(vertices[a])
                out_b.append(barys[a])
            if (da >= 0.0) != (db >= 0.0):
                inside, outside = (a, b) if da >= 0.0 else (b, a)
                di, do = distances[inside], distances[outside]
                t = di / (di - do)
                out_v.append(vertices[inside] + t * (vertices[outside] - vertices[inside]))
                out_b.append(barys[inside] + t * (barys[outside] - barys[inside]))
        vertices, barys = out_v, out_b
    if len(vertices) < 3:
        return np.zeros((0, 4)), np.zeros((0, 3))
    return np.array(vertices), np.array(barys)


# --------------------------------------------------------------------------------------------------------
# Rasterization


def _to_window(clip: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clip coords (K, 4) -> (snapped integer x, y in 1/256 px with y down (K, 2) int64, window z (K,), w (K,)).

    NDC x = -1 is the left edge, y = +1 the top edge; window z = (z_ndc + 1) / 2.
    """
    w = clip[:, 3]
    ndc = clip[:, :3] / w[:, None]
    x = (ndc[:, 0] + 1.0) * 0.5 * width
    y = (1.0 - ndc[:, 1]) * 0.5 * height
    snapped = np.stack([np.round(x * SUBPIXEL), np.round(y * SUBPIXEL)], axis=-1).astype(np.int64)
    return snapped, (ndc[:, 2] + 1.0) * 0.5, w


def _signed_area2(points: np.ndarray) -> int:
    """Twice the signed area of a polygon of snapped points (K, 2), exactly (Python ints).

    Positive = counter-clockwise as seen on screen (with y up, as OpenGL's window coordinates) = front-facing.
    With y down this is the opposite sign of `_edge`'s area: `_rasterize_triangle` takes its vertices in the
    order that makes `_edge` positive inside, so front-facing pieces are handed to it reversed.
    """
    pts = [(int(x), int(y)) for x, y in points]
    total = 0
    for k in range(len(pts)):
        (ax, ay), (bx, by) = pts[k], pts[(k + 1) % len(pts)]
        total += ax * by - bx * ay
    return -total


def _edge(a, b, px, py):
    """Edge function of a -> b at (px, py) (int64): the cross product (b - a) x (p - a) in y-down window
    coordinates, positive for points to the right of a -> b as seen on screen."""
    return (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])


def _is_top_left(a, b) -> bool:
    """Top-left rule for an edge a -> b of a triangle whose inside is where `_edge` >= 0 (y grows down).

    A top edge is horizontal with the inside below it, so it runs in +x; a left edge has the inside to its
    right, so it runs up the screen (-y). Pixel centres exactly on such an edge are covered; on any other
    edge they are not, so a shared edge covers each pixel once.
    """
    dx, dy = int(b[0] - a[0]), int(b[1] - a[1])
    return (dy == 0 and dx > 0) or dy < 0


@dataclass(frozen=True)
class _Window:
    """The pixels to rasterize: columns x0 .. x0 + width - 1 and rows y0 .. y0 + height - 1 of the image
    (the whole image, or a crop of it); fragments are numbered row-major within the window."""

    x0: int
    y0: int
    width: int
    height: int


def _window(scene: Scene, crop: Optional[tuple[int, int, int, int]]) -> _Window:
    """The full image, or `crop` = (x0, y0, width, height) in pixels, checked to lie inside it."""
    return _Window(*validate_crop(crop, scene.output.width, scene.output.height))


def _outside_window(clip: np.ndarray, width: int, height: int, window: _Window) -> np.ndarray:
    """(T,) bool: triangles that certainly cover no pixel centre of `window` (conservative, for speed only).

    Only triangles wholly in front of the eye (w > 0 at every vertex) are judged: their clipped, projected
    polygon lies inside the projected triangle, and snapping moves a vertex by at most 1/512 px, so a
    triangle whose projected bounding box misses the window's pixel centres by a pixel or more covers none.
    """
    w = clip[..., 3]
    in_front = np.all(w > 0, axis=-1)
    safe_w = np.where(w > 0, w, 1.0)
    x = (clip[..., 0] / safe_w + 1.0) * 0.5 * width
    y = (1.0 - clip[..., 1] / safe_w) * 0.5 * height
    margin = 1.0                               # pixels; far more than snapping and rounding can move
    left = x.max(axis=-1) < window.x0 + 0.5 - margin
    right = x.min(axis=-1) > window.x0 + window.width - 0.5 + margin
    above = y.max(axis=-1) < window.y0 + 0.5 - margin
    below = y.min(axis=-1) > window.y0 + window.height - 0.5 + margin
    return in_front & (left | right | above | below)


@dataclass(frozen=True)
class _Fragments:
    """The samples one sub-triangle covers: flat sample indices (N,) (pixel-major: pixel * S + sample), window
    depth (N,), barycentrics in the original triangle, perspective-correct (N, 3), and 1 / w there (N,)."""

    pixels: np.ndarray
    depth: np.ndarray
    barycentrics: np.ndarray
    inverse_w: np.ndarray

    def __getitem__(self, keep: np.ndarray) -> "_Fragments":
        return _Fragments(self.pixels[keep], self.depth[keep], self.barycentrics[keep], self.inverse_w[keep])


def _rasterize_triangle(xy: np.ndarray, z: np.ndarray, w: np.ndarray, bary: np.ndarray,
                        window: _Window, offsets: np.ndarray) -> Iterator[_Fragments]:
    """Cover one sub-triangle: snapped xy (3, 2) int64, ordered so that `_edge(xy0, xy1, xy2) > 0`.

    Yields fragments in row chunks (bounded memory for huge bounding boxes), only for pixels inside
    `window`, at each pixel's samples: offsets (S, 2), in snapped units from its top-left corner (CENTER: the
    one sample at (i + 1/2, j + 1/2) px = 256 i + 128). z: window z, w: clip w, bary: (3, 3) barycentrics of
    the three vertices in the original triangle.
    """
    area = int(_edge(xy[0], xy[1], int(xy[2][0]), int(xy[2][1])))
    # The bounding box in pixel indices: the pixels any of whose samples it may hold.
    largest, least = int(offsets.max()), int(offsets.min())
    x_end, y_end = window.x0 + window.width - 1, window.y0 + window.height - 1
    i_lo = max(window.x0, -((largest - int(xy[:, 0].min())) // SUBPIXEL))      # ceil((xmin - largest) / 256)
    i_hi = min(x_end, (int(xy[:, 0].max()) - least) // SUBPIXEL)
    j_lo = max(window.y0, -((largest - int(xy[:, 1].min())) // SUBPIXEL))
    j_hi = min(y_end, (int(xy[:, 1].max()) - least) // SUBPIXEL)
    if i_lo > i_hi or j_lo > j_hi:
        return
    # Opposite edges: lambda_k is the edge function of the edge not touching vertex k.
    edges = [(xy[1], xy[2]), (xy[2], xy[0]), (xy[0], xy[1])]
    bias = [0 if _is_top_left(a, b) else -1 for a, b in edges]     # E + bias >= 0  <=>  covered
    cols = np.arange(i_lo, i_hi + 1, dtype=np.int64)
    samples = len(offsets)
    rows_per_chunk = max(1, CHUNK_PIXELS // (len(cols) * samples))
    for j0 in range(j_lo, j_hi + 1, rows_per_chunk):
        rows = np.arange(j0, min(j_hi, j0 + rows_per_chunk - 1) + 1, dtype=np.int64)
        # (rows, columns, samples) points
        py = rows[:, None, None] * SUBPIXEL + offsets[None, None, :, 1]
        px = cols[None, :, None] * SUBPIXEL + offsets[None, None, :, 0]
        py, px = np.broadcast_arrays(py, px)
        e = [_edge(a, b, px, py) for a, b in edges]
        inside = (e[0] + bias[0] >= 0) & (e[1] + bias[1] >= 0) & (e[2] + bias[2] >= 0)
        if not inside.any():
            continue
        lam = np.stack([ek[inside] for ek in e], axis=-1).astype(np.float64) / float(area)
        # The sums below are written out, not matrix products: BLAS may round a pixel differently depending
        # on how many pixels a chunk holds, and a crop must reproduce the full frame bit for bit.
        depth = lam[:, 0] * z[0] + lam[:, 1] * z[1] + lam[:, 2] * z[2]   # window z is affine in screen space
        # Perspective-correct: interpolate attribute / w and 1 / w, then divide.
        weights = lam / w
        inverse_w = weights[:, 0] + weights[:, 1] + weights[:, 2]
        weights /= inverse_w[:, None]
        barycentrics = weights[:, :1] * bary[0] + weights[:, 1:2] * bary[1] + weights[:, 2:] * bary[2]
        pixel = (py[inside] // SUBPIXEL - window.y0) * window.width + (px[inside] // SUBPIXEL - window.x0)
        sample = np.broadcast_to(np.arange(samples), inside.shape)[inside]
        yield _Fragments(pixel * samples + sample, depth, barycentrics, inverse_w)


def _triangle_fragments(tris: _Triangles, index: int, planes, width: int, height: int, window: _Window,
                        cull_back: bool, offsets: np.ndarray) -> Iterator[_Fragments]:
    """All fragments of triangle `index`: clip, cull by the (clipped) polygon's screen area, fan, raster."""
    if not np.any(tris.face_normals[index] != 0.0):
        return                                        # zero area in space: covers nothing
    vertices, barys = _clip_polygon(tris.clip[index], planes)
    if len(vertices) == 0:
        return
    xy, z, w = _to_window(vertices, width, height)
    area = _signed_area2(xy)
    if area == 0 or (cull_back and area < 0):
        return                                        # degenerate on screen, or back-facing (clockwise)
    for k in range(1, len(xy) - 1):
        fan = [0, k, k + 1]
        sub_xy = xy[fan]
        sub_area = _signed_area2(sub_xy)
        # A fan piece whose snapped orientation disagrees with the whole polygon's (a sliver folded over by
        # snapping) is skipped: drawing it would cover pixels twice. Zero-area pieces cover nothing.
        if sub_area == 0 or (sub_area > 0) != (area > 0):
            continue
        if area > 0:
            fan = [0, k + 1, k]                       # front-facing: reverse so `_edge` is positive inside
        yield from _rasterize_triangle(xy[fan], z[fan], w[fan], barys[fan], window, offsets)


def _all_fragments(scene: Scene, tris: _Triangles, window: _Window,
                   offsets: np.ndarray = CENTER) -> Iterator[tuple[int, _Fragments]]:
    """(triangle index, fragments inside `window` at the samples `offsets`) in triangle order, fragments beyond
    the far plane (window z > 1) dropped. The projection is always the full image's."""
    width, height = scene.output.width, scene.output.height
    planes = _clip_planes(width, height)
    cull_back = scene.shading.cull == "back"
    skip = _outside_window(tris.clip, width, height, window)
    for index in np.flatnonzero(~skip).tolist():
        for frags in _triangle_fragments(tris, index, planes, width, height, window, cull_back, offsets):
            keep = frags.depth <= 1.0
            if keep.all():
                yield index, frags
            elif keep.any():
                yield index, frags[keep]


@dataclass(frozen=True)
class Visibility:
    """The visibility buffer of a scene (or of a crop of its image: then H, W are the crop's).

    triangle: (H, W) int64, the visible triangle's index across meshes in file order, -1 where uncovered;
    barycentrics: (H, W, 3) float64, perspective-correct, in the original (unclipped) triangle;
    depth: (H, W) float64 window z (0 at near, 1 at far), +inf where uncovered;
    inverse_w: (H, W) float64, 1 / w there (affine on screen, as barycentrics * inverse_w is), 0 where uncovered.
    Of several samples per pixel (`rasterize_samples`), W is the image's width times the samples, each pixel's
    samples side by side.
    """

    triangle: np.ndarray
    barycentrics: np.ndarray
    depth: np.ndarray
    inverse_w: np.ndarray


def rasterize_reference(scene: Scene, *, crop: Optional[tuple[int, int, int, int]] = None) -> Visibility:
    """Rasterize with the depth test: nearest window z wins, the lower triangle index wins exact ties.

    crop: (x0, y0, width, height) in pixels of the full image; the result is then exactly the full result's
    [y0:y0 + height, x0:x0 + width], but only the pixels inside the crop are rasterized. Raises ValueError
    for a crop that is not inside the image or has no pixels.
    """
    return _rasterize(scene, _prepare(scene), _window(scene, crop))


def rasterize_samples(scene: Scene, offsets: np.ndarray, *,
                      crop: Optional[tuple[int, int, int, int]] = None) -> Visibility:
    """`rasterize_reference` at each pixel's samples: offsets (S, 2) int, in 1/256 px from the pixel's top-left
    corner. The Visibility's arrays are (H, W * S): pixel (i, j)'s sample s at [j, i * S + s]."""
    return _rasterize(scene, _prepare(scene), _window(scene, crop), np.asarray(offsets, dtype=np.int64))


def _rasterize(scene: Scene, tris: _Triangles, window: _Window, offsets: np.ndarray = CENTER) -> Visibility:
    width, height = window.width * len(offsets), window.height
    depth = np.full(width * height, np.inf)
    triangle = np.full(width * height, -1, dtype=np.int64)
    barycentrics = np.zeros((width * height, 3))
    inverse_w = np.zeros(width * height)
    for index, frags in _all_fragments(scene, tris, window, offsets):
        # Strictly nearer only: triangles come in index order, so on an exact tie the earlier (lower) one stays.
        # Sub-triangles of one clipped polygon never share a pixel (top-left rule), so no self-ties.
        wins = frags.depth < depth[frags.pixels]
        pixels = frags.pixels[wins]
        depth[pixels] = frags.depth[wins]
        triangle[pixels] = index
        barycentrics[pixels] = frags.barycentrics[wins]
        inverse_w[pixels] = frags.inverse_w[wins]
    return Visibility(triangle.reshape(height, width), barycentrics.reshape(height, width, 3),
                      depth.reshape(height, width), inverse_w.reshape(height, width))


def coverage_reference(scene: Scene, *, crop: Optional[tuple[int, int, int, int]] = None) -> np.ndarray:
    """(H, W) int64: how many triangles cover each pixel centre, with no depth test (after clipping,
    culling and the far plane). On a closed fan or a shared edge the top-left rule makes every count 0 or 1.
    crop: as for `rasterize_reference` (H, W are then the crop's)."""
    window = _window(scene, crop)
    counts = np.zeros(window.width * window.height, dtype=np.int64)
    for _, frags in _all_fragments(scene, _prepare(scene), window):
        np.add.at(counts, frags.pixels, 1)
    return counts.reshape(window.height, window.width)
