"""A contact sheet of a frame's outputs: one labelled picture for a person to look at (`clshade render --sheet`).

Each output is drawn at the frame's own size, pixel for pixel, in a grid of at most four columns, with its name
and, where it helps to read the colours, its range in a label above it. The colours are for looking, not for
measuring: the numbers are in the .npz (`--npz`). Only numpy and Pillow (its default font): no plotting library.
"""
from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Callable, Optional, Union

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from clshade.errors import ClshadeError, UsageError
from clshade.images import to_uint8
from clshade.outputs import OUTPUTS

COLUMNS = 4
GAP = 6                     # pixels between cells and around the sheet
PAPER = (236, 236, 236)     # light, so that the black and grey backgrounds of the tiles show where a tile ends
INK = (20, 20, 20)
NO_TRIANGLE_GREY = (128, 128, 128)   # depth's background: neutral, and not on the colormap

# viridis at 8 evenly spaced stops (matplotlib's table, rounded): perceptually uniform and readable in grey, so
# equal steps of depth look like equal steps of colour. Interpolated linearly between the stops.
VIRIDIS = np.array([
    [68, 1, 84], [70, 50, 127], [54, 92, 141], [39, 127, 142],
    [31, 161, 135], [74, 194, 109], [160, 218, 57], [253, 231, 37],
], dtype=np.float32)

GOLDEN = (5 ** 0.5 - 1) / 2   # the hue step between consecutive ids

# a tile: the RGB picture and the label's lines
Tile = tuple[np.ndarray, list[str]]


def _fmt(value: float) -> str:
    return f"{value:.3g}"


def colormap(t: np.ndarray) -> np.ndarray:
    """uint8 RGB of t in [0, 1] on VIRIDIS (0 dark purple, 1 yellow), linearly interpolated between its stops."""
    t = np.clip(np.asarray(t, dtype=np.float32), 0.0, 1.0) * (len(VIRIDIS) - 1)
    low = np.minimum(np.floor(t).astype(np.intp), len(VIRIDIS) - 2)
    frac = (t - low)[..., None]
    return np.rint(VIRIDIS[low] * (1.0 - frac) + VIRIDIS[low + 1] * frac).astype(np.uint8)


def id_colors(ids: np.ndarray) -> np.ndarray:
    """uint8 RGB of integer ids, -1 (no triangle) black. The hue steps by the golden ratio from id to id, so that
    neighbouring ids (adjacent triangles of a mesh are numbered in a row) are always at least 137 degrees of hue
    apart; saturation and value come from a hash of the id, to tell apart ids whose hues come round again, and stay
    high, so that no id is near black and none is mistaken for the background."""
    ids = np.asarray(ids)
    hue = np.mod(ids.astype(np.float64) * GOLDEN, 1.0)
    h = (ids.astype(np.int64) & 0xFFFFFFFF).astype(np.uint64) * np.uint64(0x9E3779B1) & np.uint64(0xFFFFFFFF)
    h ^= h >> np.uint64(16)
    saturation = 0.6 + 0.4 * (h & np.uint64(0xFF)).astype(np.float64) / 255.0
    value = 0.8 + 0.2 * ((h >> np.uint64(8)) & np.uint64(0xFF)).astype(np.float64) / 255.0
    rgb = _hsv_to_rgb(hue, saturation, value)
    rgb[ids < 0] = 0
    return rgb


def _hsv_to_rgb(hue: np.ndarray, saturation: np.ndarray, value: np.ndarray) -> np.ndarray:
    """uint8 RGB of HSV arrays in [0, 1] (the usual six-sector formula, vectorised)."""
    sector = np.floor(hue * 6.0)
    f = hue * 6.0 - sector
    p, q, t = value * (1 - saturation), value * (1 - f * saturation), value * (1 - (1 - f) * saturation)
    sector = sector.astype(np.intp) % 6
    choices = [(value, t, p), (q, value, p), (p, value, t), (p, q, value), (t, p, value), (value, p, q)]
    rgb = np.zeros(hue.shape + (3,), dtype=np.float64)
    for index, channels in enumerate(choices):
        where = sector == index
        for c in range(3):
            rgb[..., c][where] = channels[c][where]
    return np.rint(rgb * 255.0).astype(np.uint8)


def _coverage(frame: Mapping[str, np.ndarray], fallback: np.ndarray) -> np.ndarray:
    """Where a triangle is: the frame's own answer when it has one (mask, ids or depth), else `fallback` (a
    guess from the output itself: 0 is also a real world position, so the guess is the last resort)."""
    if "mask" in frame:
        return np.asarray(frame["mask"], dtype=bool)
    for name in ("triangle_id", "mesh_id"):
        if name in frame:
            return np.asarray(frame[name]) >= 0
    if "depth" in frame:
        return np.isfinite(frame["depth"])
    return fallback


def color_tile(color: np.ndarray, frame: Mapping[str, np.ndarray]) -> Tile:
    """Colour as its PNG shows it (the same 8-bit rounding), so that the sheet can be read beside the PNG."""
    return to_uint8(color), ["color"]


def depth_tile(depth: np.ndarray, frame: Mapping[str, np.ndarray]) -> Tile:
    """Depth on viridis over its finite range, near yellow (bright) and far purple (dark), +inf neutral grey.
    The range is in the label, because a colormap alone says nothing about scene units."""
    depth = np.asarray(depth, dtype=np.float32)
    finite = np.isfinite(depth)
    tile = np.empty(depth.shape + (3,), dtype=np.uint8)
    tile[:] = NO_TRIANGLE_GREY
    if not finite.any():
        return tile, ["depth", "no triangle (grey)"]
    near, far = float(depth[finite].min()), float(depth[finite].max())
    span = far - near
    t = (far - depth[finite]) / span if span > 0 else np.ones(int(finite.sum()), dtype=np.float32)
    tile[finite] = colormap(t)
    return tile, [f"depth {_fmt(near)} .. {_fmt(far)}", "near yellow, far purple"]


def normal_tile(normal: np.ndarray, frame: Mapping[str, np.ndarray]) -> Tile:
    """Normals as RGB (n + 1) / 2, the usual normal-map colours (+x red, +y green, +z blue), background black
    (a zero normal would otherwise be mid grey, a colour real normals never take but easy to misread)."""
    normal = np.asarray(normal, dtype=np.float32)
    covered = _coverage(frame, np.any(normal != 0, axis=-1))
    tile = to_uint8((normal + 1.0) * 0.5)
    tile[~covered] = 0
    return tile, ["normal", "rgb = (n + 1) / 2"]


def position_tile(position: np.ndarray, frame: Mapping[str, np.ndarray]) -> Tile:
    """World positions with each axis stretched over the covered pixels' bounding box to RGB, background black:
    the scene's extent, not the world's, fills the colour range. The box is in the label."""
    position = np.asarray(position, dtype=np.float32)
    covered = _coverage(frame, np.any(position != 0, axis=-1))
    tile = np.zeros(position.shape, dtype=np.uint8)
    if not covered.any():
        return tile, ["position", "no triangle"]
    points = position[covered].astype(np.float64)
    low, high = points.min(axis=0), points.max(axis=0)
    span = np.where(high > low, high - low, 1.0)
    tile[covered] = to_uint8(((points - low) / span).astype(np.float32))
    return tile, ["position (xyz = rgb)"] + [f"{axis} {_fmt(lo)} .. {_fmt(hi)}"
                                             for axis, lo, hi in zip("xyz", low, high)]


def _id_tile(name: str, ids: np.ndarray) -> Tile:
    """Ids in hashed colours (id_colors), -1 black; the label gives the ids seen, to tell an empty tile from a
    tile of one id."""
    ids = np.asarray(ids)
    drawn = ids[ids >= 0]
    if drawn.size == 0:
        return id_colors(ids), [name, "none (black)"]
    return id_colors(ids), [name, f"{int(drawn.min())} .. {int(drawn.max())}, {len(np.unique(drawn))} seen"]


def triangle_id_tile(ids: np.ndarray, frame: Mapping[str, np.ndarray]) -> Tile:
    return _id_tile("triangle_id", ids)


def mesh_id_tile(ids: np.ndarray, frame: Mapping[str, np.ndarray]) -> Tile:
    return _id_tile("mesh_id", ids)


def barycentrics_tile(barycentrics: np.ndarray, frame: Mapping[str, np.ndarray]) -> Tile:
    """Barycentrics as RGB directly: each triangle shows its corners red, green and blue, so triangle edges and
    vertex order can be seen."""
    return to_uint8(np.asarray(barycentrics, dtype=np.float32)), ["barycentrics", "rgb = (b0, b1, b2)"]


def mask_tile(mask: np.ndarray, frame: Mapping[str, np.ndarray]) -> Tile:
    """Mask white on black; the label counts the covered pixels."""
    mask = np.asarray(mask, dtype=bool)
    tile = np.where(mask[..., None], np.uint8(255), np.uint8(0)).repeat(3, axis=-1)
    return tile, ["mask", f"{int(mask.sum())} px ({100.0 * mask.mean():.0f}%)"]


def other_tile(name: str, values: np.ndarray) -> Tile:
    """Anything else (an output this module does not know yet): grey, or RGB for 3 components, stretched over
    its finite range, so that a new output still shows on a sheet."""
    values = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(values)
    tile = np.zeros(values.shape, dtype=np.float32)
    if finite.any():
        low, high = values[finite].min(), values[finite].max()
        tile[finite] = (values[finite] - low) / (high - low) if high > low else 1.0
    tile = to_uint8(tile)
    lines = [name] + ([f"{_fmt(low)} .. {_fmt(high)}"] if finite.any() else [])
    return (tile if tile.ndim == 3 else np.repeat(tile[..., None], 3, axis=-1)), lines


TILES: dict[str, Callable[[np.ndarray, Mapping[str, np.ndarray]], Tile]] = {
    "color": color_tile, "depth": depth_tile, "normal": normal_tile, "position": position_tile,
    "triangle_id": triangle_id_tile, "mesh_id": mesh_id_tile, "barycentrics": barycentrics_tile,
    "mask": mask_tile,
}


def _frame_shape(frame: Mapping[str, np.ndarray]) -> tuple[int, int]:
    """The one (height, width) of every array: a sheet shows one view (a stacked many-view Frame is refused)."""
    if not frame:
        raise UsageError("sheet: the frame holds no outputs")
    shapes = {name: np.shape(array)[:2] for name, array in frame.items()}
    for name, array in frame.items():
        array = np.asarray(array)
        if array.ndim not in (2, 3) or (array.ndim == 3 and array.shape[2] != 3):
            raise UsageError(f"sheet: {name} has shape {array.shape}; a sheet shows one view: (H, W) or "
                             f"(H, W, 3) arrays")
    if len(set(shapes.values())) != 1:
        raise UsageError(f"sheet: the outputs differ in size: {shapes}")
    return next(iter(shapes.values()))


def _tiles(frame: Mapping[str, np.ndarray]) -> list[Tile]:
    """Each output's tile, colour first and then in OUTPUTS' order (the order of docs/scene-format.md), whatever
    order the mapping has, so that every sheet reads the same way; unknown names come last."""
    names = [name for name in OUTPUTS if name in frame] + [name for name in frame if name not in OUTPUTS]
    return [TILES[name](frame[name], frame) if name in TILES else other_tile(name, frame[name]) for name in names]


def output_sheet(frame: Mapping[str, np.ndarray], *, title: Optional[str] = None) -> np.ndarray:
    """One (H', W', 3) uint8 picture of every output in `frame` (a clshade.Frame or any mapping of name to an
    (H, W) or (H, W, 3) array): a grid of at most four columns, row by row, each cell a label (the name, then
    ranges) above the output at the frame's size, 1:1. A cell is widened (the tile centred) when its label is
    wider than the frame, so that small frames still have readable labels. `title` is a line above the grid."""
    height, width = _frame_shape(frame)
    tiles = _tiles(frame)
    font = ImageFont.load_default()
    line_height = font.getbbox("Ay")[3] + 3
    text_width = max(font.getbbox(line)[2] for _, lines in tiles for line in lines)
    cell_width = max(width, int(text_width))
    label_height = line_height * max(len(lines) for _, lines in tiles) + 2
    cell_height = label_height + height
    columns = min(COLUMNS, len(tiles))
    rows = -(-len(tiles) // columns)
    top = GAP + (line_height + GAP if title else 0)
    sheet_width = GAP + columns * (cell_width + GAP)
    if title:
        sheet_width = max(sheet_width, 2 * GAP + int(font.getbbox(title)[2]))
    sheet = Image.new("RGB", (sheet_width, top + rows * (cell_height + GAP)), PAPER)
    draw = ImageDraw.Draw(sheet)
    if title:
        draw.text((GAP, GAP), title, fill=INK, font=font)
    for index, (tile, lines) in enumerate(tiles):
        x = GAP + (index % columns) * (cell_width + GAP)
        y = top + (index // columns) * (cell_height + GAP)
        for number, line in enumerate(lines):
            draw.text((x, y + number * line_height), line, fill=INK, font=font)
        sheet.paste(Image.fromarray(np.ascontiguousarray(tile)),
                    (x + (cell_width - width) // 2, y + label_height))
    return np.array(sheet)


def save_sheet(path: Union[Path, str], frame: Mapping[str, np.ndarray], *, title: Optional[str] = None) -> None:
    """Writes output_sheet(frame) as an RGB PNG; a path that cannot be written is one ClshadeError line."""
    image = Image.fromarray(output_sheet(frame, title=title))
    try:
        image.save(path, format="PNG")
    except OSError as error:
        raise ClshadeError(f"{path}: cannot write sheet: {error}") from None
