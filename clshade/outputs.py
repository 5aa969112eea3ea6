"""The per-pixel outputs a frame can give (docs/outputs.md), how the raster stage lays them out on the device, and
`Frame`, the mapping a render with `outputs=` returns.

Every output comes from the visible fragment at the pixel centre, the one the colour shows. Only what a frame asks
for is computed: the raster stage is built for its set of outputs (kernels/outputs.h), and a frame without
"color" runs no lighting at all.
"""
from __future__ import annotations

from collections.abc import Mapping
from typing import Iterator, Sequence, Union

import numpy as np

from clshade.errors import UsageError

OUTPUTS = ("color", "depth", "normal", "position", "triangle_id", "mesh_id", "barycentrics", "mask")

# the outputs besides colour, as outputs.h writes them: (components, the dtype of the plane's 4-byte values), in
# the order of their planes
PLANES = {
    "depth": (1, np.float32),
    "normal": (3, np.float32),
    "position": (3, np.float32),
    "barycentrics": (3, np.float32),
    "triangle_id": (1, np.int32),
    "mesh_id": (1, np.int32),
    "mask": (1, np.int32),
}


def validate_outputs(outputs: Union[str, Sequence[str]]) -> tuple[str, ...]:
    """The outputs asked for, each once, in OUTPUTS' order; a single name may be given as a string."""
    names = (outputs,) if isinstance(outputs, str) else outputs
    try:
        names = tuple(names)
    except TypeError:
        raise UsageError(f"outputs: expected a sequence of names, got {type(outputs).__name__}") from None
    for name in names:
        if name not in OUTPUTS:
            raise UsageError(f"outputs: unknown output {name!r}; the outputs are {', '.join(OUTPUTS)}")
    if not names:
        raise UsageError(f"outputs: name at least one of {', '.join(OUTPUTS)}")
    return tuple(name for name in OUTPUTS if name in names)


def plane_layout(outputs: tuple[str, ...]) -> dict[str, int]:
    """Each plane output's first plane in the planes buffer (an output of k components takes k planes)."""
    layout, first = {}, 0
    for name in PLANES:
        if name in outputs:
            layout[name] = first
            first += PLANES[name][0]
    return layout


def plane_count(outputs: tuple[str, ...]) -> int:
    return sum(PLANES[name][0] for name in PLANES if name in outputs)


def unpack_planes(planes: np.ndarray, outputs: tuple[str, ...], shape: tuple[int, int]) -> dict[str, np.ndarray]:
    """The plane outputs asked for, in their contract dtypes, from the int32 planes read back (plane_count x
    pixels): views of them, but the mask's bools."""
    height, width = shape
    arrays = {}
    for name, first in plane_layout(outputs).items():
        components, dtype = PLANES[name]
        values = planes[first * height * width:(first + components) * height * width].view(dtype)
        arrays[name] = values.reshape((height, width, components) if components > 1 else (height, width))
    if "mask" in arrays:
        arrays["mask"] = arrays["mask"] != 0
    return arrays


class Frame(Mapping):
    """A frame's per-pixel outputs: a read-only mapping from output name to numpy array, holding exactly the
    outputs asked for (`frame["depth"]`, also `frame.depth`). Arrays of many views (Renderer.render_many) are
    stacked on a first axis of views."""

    def __init__(self, arrays: dict[str, np.ndarray]):
        self._arrays = dict(arrays)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._arrays[name]
        except KeyError:
            asked = ", ".join(self._arrays)
            raise KeyError(f"{name!r}: this frame holds {asked}" if name in OUTPUTS
                           else f"{name!r}: not an output; the outputs are {', '.join(OUTPUTS)}") from None

    def __getattr__(self, name: str) -> np.ndarray:
        if name.startswith("_"):
            raise AttributeError(name)
        try:
            return self[name]
        except KeyError as error:
            raise AttributeError(error.args[0]) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._arrays)

    def __len__(self) -> int:
        return len(self._arrays)

    def __repr__(self) -> str:
        shapes = ", ".join(f"{name}: {array.dtype}{list(array.shape)}" for name, array in self._arrays.items())
        return f"Frame({shapes})"
