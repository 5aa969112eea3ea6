"""The stages of a frame, each declared once, and the plan that enqueues them.

transform (vertices) -> [light: Gouraud's vertices] -> setup (triangles: cull, clip, snap, count per tile) ->
[light: flat's triangles] -> scan and bin (tile lists) -> raster (each tile's visibility buffer) and shade (its
pixels) -> readback, by the Renderer. docs/architecture.md draws it.

A kernel's arguments are set by the names its source declares, from the frame's buffers (clshade.buffers) and
`frame`, its frame_params_t: the kernel's signature is the one list of them.
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Iterator, Mapping, Optional

import numpy as np
import pyopencl as cl

from clshade.constants import GROUP, RASTER_GROUP, SETUP_LANES
from clshade.device import ComputeDevice, kernel_arguments
from clshade.errors import DeviceError
from clshade.variant import Variant


@dataclass(frozen=True)
class Stage:
    """One kernel launch of a frame."""

    timing: str                                        # its name in Renderer.stage_times_ms()
    source: str                                        # kernels/ file
    kernel: str
    options: Callable[[Variant, tuple[str, ...]], list[str]]   # build options, from the variant and what it writes
    work_items: Callable[[np.ndarray, Variant], int]   # from the frame_params_t
    group: int = GROUP


def _lane_groups(n: int, variant: Variant) -> int:
    """Work-items for n points lit shade_lanes at a time."""
    return -(-n // variant.shade_lanes)


TRANSFORM = Stage("transform", "geometry.cl", "transform_vertices", lambda v, _: v.geometry_options(),
                  lambda p, v: int(p["n_vertices"]))
LIGHT_VERTICES = Stage("light", "light.cl", "light_vertices", lambda v, _: v.light_options(),
                       lambda p, v: _lane_groups(int(p["n_vertices"]), v))
SETUP = Stage("setup", "geometry.cl", "setup_triangles", lambda v, _: v.geometry_options(),
              lambda p, v: -(-int(p["n_tris"]) // SETUP_LANES))
LIGHT_TRIANGLES = Stage("light", "light.cl", "light_triangles", lambda v, _: v.light_options(),
                        lambda p, v: _lane_groups(int(p["n_tris"]), v))
SCAN = Stage("bin", "geometry.cl", "scan_tile_counts", lambda v, _: v.geometry_options(), lambda p, v: 1,
             group=1)
BIN = Stage("bin", "geometry.cl", "bin_triangles", lambda v, _: v.geometry_options(),
            lambda p, v: int(p["n_tris"]) + int(p["overflow_capacity"]))
RASTER = Stage("raster+shade", "raster.cl", "rasterize_tiles", lambda v, writes: v.raster_options(writes),
               lambda p, v: int(p["n_tiles"]), RASTER_GROUP)
ZEROED_BEFORE_SETUP = ("counts", "tile_counts")   # what setup counts into


def stages_of(variant: Variant, writes: tuple[str, ...] = ("color",)) -> list[Stage]:
    """The launches of a frame drawn with `variant` that writes these outputs, in order: lighting only for a
    colour."""
    lit = "color" in writes
    return [TRANSFORM, *([LIGHT_VERTICES] if lit and variant.method == "gouraud" else []), SETUP,
            *([LIGHT_TRIANGLES] if lit and variant.method == "flat" else []), SCAN, BIN, RASTER]


# one command of a frame: its stage's timing name (None: not timed) and what enqueues it
Step = tuple[Optional[str], Callable[[cl.CommandQueue], cl.Event]]


@dataclass(eq=False)
class Plan:
    """A frame's commands up to the readback, their kernels' arguments set once (but `frame`, set again for each
    view), and the images they draw."""
    steps: list[Step]
    image: cl.Buffer
    planes: cl.Buffer          # the per-pixel outputs but colour (clshade.outputs)
    row_pitch: int
    generation: int            # the buffers' generation it was made with
    kernels: list[cl.Kernel]   # each takes the frame_params_t first
    frame: np.ndarray          # the frame_params_t they have
    output_arguments: list[tuple[cl.Kernel, int, str]]   # (kernel, index, "image" or "planes")
    view: int = 0              # the Renderer's count of camera moves when `frame` was set

    def set_frame(self, frame: np.ndarray, view: int) -> None:
        """Another frame_params_t (a moved camera's view axis) for every kernel of the plan."""
        for kernel in self.kernels:
            kernel.set_arg(0, frame)
        self.frame, self.view = frame, view

    @contextmanager
    def drawing_into(self, buffers: Mapping[str, cl.Buffer]) -> Iterator[None]:
        """The commands enqueued inside write the outputs named in `buffers` ("image", "planes": the kernels'
        arguments) there instead of into the plan's own; afterwards the kernels hold the plan's own again (an
        enqueued kernel keeps the arguments it was enqueued with), so that none keeps a buffer released with the
        frame."""
        try:
            self._set_outputs(buffers)
            yield
        finally:
            self._set_outputs({name: self.image if name == "image" else self.planes for name in buffers})

    def _set_outputs(self, buffers: Mapping[str, cl.Buffer]) -> None:
        for kernel, index, name in self.output_arguments:
            if name in buffers:
                kernel.set_arg(index, buffers[name])


def _bound_kernel(device: ComputeDevice, stage: Stage, options: list[str], values: Mapping[str, object],
                  arguments: tuple[str, ...]) -> cl.Kernel:
    kernel = cl.Kernel(device.program(stage.source, options), stage.kernel)
    for index, name in enumerate(arguments):
        if name not in values:
            raise DeviceError(f"{stage.source}: {stage.kernel} takes an argument {name!r}, which the host does "
                              f"not have (clshade.buffers names them)")
        kernel.set_arg(index, values[name])
    return kernel


def _launch(kernel: cl.Kernel, work_items: int, group: int) -> Callable[[cl.CommandQueue], cl.Event]:
    padded = max(group, -(-work_items // group) * group)
    return lambda queue: cl.enqueue_nd_range_kernel(queue, kernel, (padded,), (group,))


def _fill(buffer: cl.Buffer) -> Callable[[cl.CommandQueue], cl.Event]:
    return lambda queue: cl.enqueue_fill_buffer(queue, buffer, np.int32(0), 0, buffer.size)


def make_plan(device: ComputeDevice, variant: Variant, writes: tuple[str, ...], frame: np.ndarray,
              buffers: Mapping[str, cl.Buffer], image: cl.Buffer, planes: cl.Buffer, generation: int) -> Plan:
    """The plan of a frame drawn with `variant` that writes the outputs `writes` (clshade.outputs, or
    COVERAGE_COUNT) into `image` (the colour, or the coverage's int image) and `planes` (the other outputs),
    with `frame` its frame_params_t."""
    values = {**buffers, "frame": frame, "image": image, "planes": planes}
    steps: list[Step] = []
    kernels = []
    output_arguments = []
    for stage in stages_of(variant, writes):
        if stage is SETUP:
            steps += [(None, _fill(buffers[name])) for name in ZEROED_BEFORE_SETUP]
        arguments = kernel_arguments(stage.source, stage.kernel)
        kernel = _bound_kernel(device, stage, stage.options(variant, writes), values, arguments)
        kernels.append(kernel)
        output_arguments += [(kernel, index, name) for index, name in enumerate(arguments)
                             if name in ("image", "planes")]
        steps.append((stage.timing, _launch(kernel, stage.work_items(frame, variant), stage.group)))
    # the Renderer makes the host's arrays while the stages before the last run
    assert all(kernel is kernels[-1] for kernel, _, _ in output_arguments), "only the last stage writes outputs"
    return Plan(steps, image, planes, int(frame["row_pitch"]), generation, kernels, frame, output_arguments)
