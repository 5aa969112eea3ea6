"""The Renderer: a scene kept on one OpenCL device for repeated frames. The stages are clshade.stages', the
buffers clshade.buffers', the outputs' layout clshade.outputs'; this is the facade over them, and the loop that
enqueues a frame (or many views) and reads it back."""
from __future__ import annotations

from collections import deque
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Iterable, Iterator, NamedTuple, Optional, Sequence, Union

import numpy as np
import pyopencl as cl

from clshade import layout
from clshade.buffers import DeviceBuffers
from clshade.constants import GUARD_PX, PLAN_CACHE_SIZE, TILE_H, TILE_W, VARIANT_CACHE_SIZE
from clshade.device import ComputeDevice, DeviceInfo
from clshade.device_choice import choose_device
from clshade.errors import DeviceError, UsageError
from clshade.outputs import PLANES, Frame, plane_count, unpack_planes, validate_outputs
from clshade.packing import pack_lights, pack_materials, pack_meshes, pack_xforms
from clshade.readback import HostTarget, enqueue_read, host_empty, host_target
from clshade.scene import Camera, Light, Scene
from clshade.scenefile import load_scene, validate_built_scene, validate_camera, validate_crop, validate_lights
from clshade.stages import Plan, Step, make_plan
from clshade.transforms import view_axis
from clshade.variant import COVERAGE_COUNT, Variant

class Renderer:
    """Keeps a scene on one device for repeated frames: context, compiled programs and buffers.

    `Renderer(scene)` uploads the meshes once; `update(camera=..., lights=...)` changes the view or the lights
    without touching them; `render()` draws a frame (`outputs=`: its per-pixel outputs, docs/outputs.md), and
    `render_many(cameras)` / `iter_views(cameras)` the frames of many views. crop=(x0, y0, width, height) draws
    only that rectangle of the image (pixel for pixel the full frame's), e.g. for a quick probe at full
    resolution. device: a name or DeviceInfo (see clshade.device), or a ComputeDevice to share with other
    renderers.
    """

    def __init__(self, scene: Union[Scene, str, Path], *,
                 device: Union[None, str, DeviceInfo, ComputeDevice] = None,
                 crop: Optional[tuple[int, int, int, int]] = None, **options: object):
        # a scene from a file is valid already; one built in code is checked by the file's rules here
        scene = load_scene(scene) if not isinstance(scene, Scene) else validate_built_scene(scene)
        self.scene = scene.with_options(**options) if options else scene
        if isinstance(device, ComputeDevice):
            self.device = device   # shared: its context and built kernels serve several renderers
        else:
            self.device = ComputeDevice(device if isinstance(device, DeviceInfo) else choose_device(device))
        out = self.scene.output
        x0, y0, self.width, self.height = validate_crop(crop, out.width, out.height)
        self._origin = (x0, y0)
        self.tiles_x, self.tiles_y = -(-self.width // TILE_W), -(-self.height // TILE_H)
        meshes = pack_meshes(self.scene)
        self._centres = meshes.centres
        self.n_vertices, self.n_tris = len(meshes.object_positions), len(meshes.faces)
        self.buffers = DeviceBuffers(self.device, self.scene.name, meshes, (self.width, self.height),
                                     self.tiles_x * self.tiles_y)
        self._timeline: list[tuple[str, cl.Event]] = []
        # render()'s options -> their variant; (variant, the outputs it writes) -> the frame's plan
        self._variants: dict[tuple, Variant] = {}
        self._plans: dict[tuple[Variant, tuple[str, ...]], Plan] = {}
        self._view = 0   # camera moves so far
        # Views iter_views enqueues before it collects the first of them. A CPU runtime's threads fill every core
        # while a frame runs, so there the host's work for the next view would compete with the kernels instead of
        # overlapping them (measured in docs/outputs.md).
        self.views_ahead = 0 if self.device.info.is_cpu else 1
        self.buffers.write("xforms", pack_xforms(self.scene, self._centres))
        self._upload_lights()

    def update(self, *, camera: Optional[Camera] = None, lights: Optional[Sequence[Light]] = None) -> None:
        """Moves the camera and/or replaces the lights; meshes and programs stay."""
        if camera is not None:
            self._set_camera(camera)
        if lights is not None:
            self.scene = replace(self.scene, lights=tuple(validate_lights(self.scene.name, lights)))
            self._variants.clear()   # the lights choose the specialized kernels
            self._upload_lights()

    def _set_camera(self, camera: Camera, *, blocking: bool = True) -> list[np.ndarray]:
        """The camera's view on the device; returns the host arrays written, which a write that does not block
        must outlive."""
        camera = validate_camera(self.scene.name, camera)
        if (camera.projection == "orthographic") != (self.scene.camera.projection == "orthographic"):
            self._variants.clear()   # the kind of projection chooses the lighting's view vector
        self.scene = replace(self.scene, camera=camera)
        self._view += 1   # the plans' frame_params_t hold the old view axis
        xforms, lights = pack_xforms(self.scene, self._centres), pack_lights(self.scene)
        self.buffers.write("xforms", xforms, blocking=blocking)
        self.buffers.write("lights", lights, blocking=blocking)   # their positions are eye-relative
        return [xforms, lights]

    def _upload_lights(self) -> None:
        lights = pack_lights(self.scene)
        self.n_lights = len(lights)
        self.buffers.write("lights", lights)
        self.buffers.write("materials", pack_materials(self.scene))

    # -- a frame ------------------------------------------------------------------------------------------

    def variant(self, *, dtype: type = np.float32, **options: object) -> Variant:
        """The variant key a render() call with these options would build and run."""
        # each value's type too: True and 1 are equal keys, but only one of them passes the checks
        key = (dtype, tuple((name, type(value), value) for name, value in options.items()))
        try:
            return self._variants[key]
        except (KeyError, TypeError):   # TypeError: an unhashable option, which the checks below refuse
            pass
        scene = self.scene.with_options(**options)
        if np.dtype(dtype) not in (np.dtype(np.uint8), np.dtype(np.float32)):
            raise UsageError(f"dtype: expected numpy.float32 or numpy.uint8, got {np.dtype(dtype)}")
        variant = Variant.of(scene, scene.shading, "uint8" if np.dtype(dtype) == np.uint8 else "float32")
        if variant.precision == "float64" and not self.device.info.has_fp64:
            raise DeviceError(f"precision float64: {self.device.info.label} has no cl_khr_fp64")
        if len(self._variants) >= VARIANT_CACHE_SIZE:
            self._variants.clear()
        self._variants[key] = variant
        return variant

    def render(self, *, method: Optional[str] = None, model: Optional[str] = None, dtype: type = np.float32,
               outputs: Union[None, str, Sequence[str]] = None, **options: object) -> Union[np.ndarray, Frame]:
        """Draws one frame.

        Returns (height, width, 3): float32 linear RGB in [0, 1], or with dtype=numpy.uint8 the PNG's 8-bit
        values. outputs: names of per-pixel outputs (clshade.outputs.OUTPUTS; docs/outputs.md): a Frame of
        exactly those instead, "color" among them only when asked. Keyword options override the scene's
        `[shading]` table for this frame (cull, precision, math, renormalize, kernels, sample_shading), and
        samples its `[output] samples` (1, 4 or 16: the colour anti-aliased; the other outputs stay at the pixel
        centre).
        """
        if "size" in options:
            raise UsageError("size: a Renderer draws one size; make a Renderer of scene.with_options(size=...)")
        variant = self.variant(dtype=dtype, method=method, model=model, **options)
        if outputs is None:
            return self._draw(variant, COLOR)["color"]
        return Frame(self._draw(variant, validate_outputs(outputs)))

    def iter_views(self, cameras: Iterable[Camera], outputs: Union[None, str, Sequence[str]] = None,
                   **options: object) -> Iterator[Union[np.ndarray, Frame]]:
        """Each camera's frame in turn, as render(outputs=..., **options) gives it after update(camera=...), bit
        for bit; one view at a time is held, however many there are. The meshes and programs stay on the device,
        and only the view is written for each camera; on a device other than a CPU each view is enqueued before
        the last one is read back, so that the host's work overlaps the device's (views_ahead). The Renderer's
        own camera is the same afterwards."""
        writes = COLOR if outputs is None else validate_outputs(outputs)
        for arrays in self._views(cameras, writes, options):
            yield arrays["color"] if outputs is None else Frame(arrays)

    def render_many(self, cameras: Sequence[Camera], outputs: Union[None, str, Sequence[str]] = None,
                    **options: object) -> Union[np.ndarray, Frame]:
        """The frames of many cameras (iter_views'), stacked: (N, height, width, 3), or with outputs a Frame of
        arrays with a first axis of N."""
        cameras = list(cameras)
        writes = COLOR if outputs is None else validate_outputs(outputs)
        variant = self.variant(**{"dtype": np.float32, **options})
        # page-aligned, so that a device sharing the host's memory draws each view where it is returned
        stacked = {name: host_empty((len(cameras), *self._output_shape(name)), _output_dtype(variant, name))
                   for name in writes}
        for index, arrays in enumerate(self._views(cameras, writes, options, stacked)):
            for name, array in arrays.items():
                if not np.shares_memory(array, stacked[name][index]):
                    stacked[name][index] = array
        return stacked["color"] if outputs is None else Frame(stacked)

    def coverage_counts(self, **options: object) -> np.ndarray:
        """A debug output: (height, width) int32, how many screen triangles cover each pixel centre, before the
        depth test (a clipped triangle's pieces count one each). A closed mesh with cull="back" covers each
        pixel it hides exactly once, and the triangles around a shared edge never both."""
        return self._draw(self.variant(**options), COVERAGE_COUNT)["coverage_count"]

    def triangle_ids(self, **options: object) -> np.ndarray:
        """(height, width) int32, the triangle drawn at each pixel (numbered across meshes in scene order) by a
        frame with these options, -1 where the background shows: render(outputs="triangle_id")'s."""
        return self._draw(self.variant(**options), ("triangle_id",))["triangle_id"]

    def stage_times_ms(self) -> dict[str, float]:
        """The last frame's device time per stage in ms, from OpenCL profiling events: transform, light (Gouraud's
        vertices or flat's triangles), setup, bin, raster+shade and readback. The Renderer's ComputeDevice must
        have been made with profile=True."""
        if not self.device.profile:
            raise DeviceError("stage times need a profiling queue: Renderer(scene, device=ComputeDevice(info, "
                              "profile=True))")
        times: dict[str, float] = {}
        for stage, event in self._timeline:
            times[stage] = times.get(stage, 0.0) + (event.profile.end - event.profile.start) * 1e-6
        return times

    def _frame_params(self, row_pitch: int) -> np.ndarray:
        out, buffers = self.scene.output, self.buffers
        frame = np.zeros((), dtype=layout.frame_params_dtype)
        frame["image_size"] = (out.width, out.height)
        frame["origin"] = self._origin
        frame["region_size"] = (self.width, self.height)
        frame["guard_ndc"] = (GUARD_PX / (out.width / 2.0), GUARD_PX / (out.height / 2.0))
        frame["tiles_x"] = self.tiles_x
        frame["n_tiles"] = self.tiles_x * self.tiles_y
        frame["n_vertices"] = self.n_vertices
        frame["n_tris"] = self.n_tris
        frame["overflow_capacity"] = buffers.overflow_capacity
        frame["tile_list_capacity"] = buffers.tile_list_capacity
        frame["n_lights"] = self.n_lights
        frame["row_pitch"] = row_pitch
        frame["background"][:3] = out.background
        frame["view_axis"][:3] = view_axis(self.scene.camera)
        eye = np.asarray(self.scene.camera.eye, dtype=np.float64)
        frame["eye_high"][:3] = eye
        frame["eye_low"][:3] = eye - frame["eye_high"][:3]
        return frame

    def _plan(self, variant: Variant, writes: tuple[str, ...]) -> Plan:
        """The frame's plan, made again where a buffer it holds was replaced, its frame_params_t set again where
        the camera moved."""
        key = (variant, writes)
        plan = self._plans.get(key)
        if plan is None or plan.generation != self.buffers.generation:
            if len(self._plans) >= PLAN_CACHE_SIZE:
                self._plans.clear()
            image, pitch = self.buffers.image(_image_dtype(variant, writes))
            plan = make_plan(self.device, variant, writes, self._frame_params(pitch), self.buffers.named,
                             image, self.buffers.planes(plane_count(writes)), self.buffers.generation)
            plan.view = self._view
            self._plans[key] = plan
        elif plan.view != self._view:
            plan.set_frame(self._frame_params(plan.row_pitch), self._view)
        return plan

    def _output_shape(self, name: str) -> tuple[int, ...]:
        """An output's (or the coverage counts') array shape for this Renderer's region."""
        components = 3 if name == "color" else PLANES[name][0] if name in PLANES else 1
        return (self.height, self.width, components) if components > 1 else (self.height, self.width)

    def _draw(self, variant: Variant, writes: tuple[str, ...]) -> dict[str, np.ndarray]:
        """A frame drawn now: the clipped-triangle overflow and the tile lists are sized by their last frame's
        need, and a frame that outgrew either is drawn again, larger."""
        with _device_errors(self):
            while True:
                job = self._enqueue_frame(variant, writes)
                arrays = self._finish(job)
                if arrays is not None:
                    return arrays
                self.buffers.grow(job.counts)

    def _views(self, cameras: Iterable[Camera], writes: tuple[str, ...], options: dict,
               into: Optional[dict[str, np.ndarray]] = None) -> Iterator[dict[str, np.ndarray]]:
        """Each camera's frame, enqueued up to views_ahead views before it is collected; into: arrays stacked on a
        first axis of views, whose slices the colour is read into."""
        own_camera = self.scene.camera
        in_flight: deque = deque()
        try:
            with _device_errors(self):
                for index, camera in enumerate(cameras):
                    # a write that does not block is what lets a view go ahead, and only that: PoCL runs the
                    # frame after it slower than after a blocking one (docs/performance.md)
                    keep = self._set_camera(camera, blocking=self.views_ahead == 0)
                    variant = self.variant(**{"dtype": np.float32, **options})
                    job = self._enqueue_frame(variant, writes, keep,
                                              into["color"][index] if into and "color" in into else None)
                    in_flight.append((camera, variant, job))
                    if len(in_flight) > self.views_ahead:
                        yield self._collect(*in_flight.popleft(), writes)
                while in_flight:
                    yield self._collect(*in_flight.popleft(), writes)
        finally:
            self.device.queue.finish()   # nothing enqueued may outlive the host arrays it reads or writes
            self._set_camera(own_camera)

    def _collect(self, camera: Camera, variant: Variant, job: "_Job", writes: tuple[str, ...]
                 ) -> dict[str, np.ndarray]:
        """An enqueued view's arrays; one that outgrew a buffer is drawn again, on its own."""
        arrays = self._finish(job)
        if arrays is None:
            self.buffers.grow(job.counts)
            self._set_camera(camera)
            arrays = self._draw(variant, writes)
        return arrays

    def _enqueue_frame(self, variant: Variant, writes: tuple[str, ...], keep: Sequence[np.ndarray] = (),
                       color: Optional[np.ndarray] = None) -> "_Job":
        """Enqueues a frame's stages and the readback of its images and counts, none blocking: the host wakes
        once, when the in-order queue has run everything. color: where to read a colour image into. On a device
        that shares the host's memory the image and planes are drawn where they are returned (clshade.readback)."""
        plan = self._plan(variant, writes)
        self._timeline = []
        *earlier, last = plan.steps   # only the last, the raster stage's, writes the image and planes (clshade.stages)
        try:
            self._enqueue_steps(earlier)
            # the host's arrays are made while the device runs the earlier stages
            targets = self._host_targets(plan, variant, writes, color)
            in_place = {t.argument: t.in_place for t in targets.values() if t.in_place is not None}
            with plan.drawing_into(in_place):
                self._enqueue_steps([last])
            counts, done = self._enqueue_readback(targets.values())
        except BaseException:
            self.device.queue.finish()   # nothing enqueued may outlive the host arrays and buffers it writes
            raise
        images = {writes[0]: targets["image"].array} if "image" in targets else {}
        planes = targets["planes"].array if "planes" in targets else None
        return _Job(writes, images, planes, counts, done, plan.frame, [*keep, *in_place.values()])

    def _host_targets(self, plan: Plan, variant: Variant, writes: tuple[str, ...], color: Optional[np.ndarray]
                      ) -> dict[str, HostTarget]:
        """Where the frame's image (its colour, or the coverage counts) and planes land on the host."""
        targets = {}
        if writes == COVERAGE_COUNT or "color" in writes:
            image = color if color is not None else host_empty(self._output_shape(writes[0]),
                                                               _image_dtype(variant, writes))
            targets["image"] = host_target(self.device, "image", image, plan.image, plan.row_pitch)
        if plane_count(writes):
            planes = host_empty((plane_count(writes) * self.width * self.height,), np.int32)
            targets["planes"] = host_target(self.device, "planes", planes, plan.planes)
        return targets

    def _enqueue_readback(self, targets: Iterable[HostTarget]) -> tuple[np.ndarray, cl.Event]:
        """Enqueues the readback of the frame's counts and targets: the counts and the last event."""
        queue = self.device.queue
        # the counts first: on PoCL a copy into host memory returns only once the frame has run, so a copy enqueued
        # after it would wait for the frame, where it could have been enqueued while the frame ran
        counts = np.empty((), dtype=layout.frame_counts_dtype)
        done = cl.enqueue_copy(queue, counts, self.buffers.named["counts"], is_blocking=False)
        for target in targets:
            events = enqueue_read(queue, target)
            done = events[-1]
            if self.device.profile:
                self._timeline += [("readback", event) for event in events]
        return counts, done

    def _enqueue_steps(self, steps: Sequence[Step]) -> None:
        for stage, enqueue in steps:
            event = enqueue(self.device.queue)
            if stage and self.device.profile:
                self._timeline.append((stage, event))

    def _finish(self, job: "_Job") -> Optional[dict[str, np.ndarray]]:
        """A job's arrays once the device has run it, in OUTPUTS' order; None where it outgrew a buffer (a count
        in frame_counts_t past its capacity in the job's frame_params_t), so that it was not drawn whole."""
        job.done.wait()
        if (int(job.counts["overflow_pieces"]) > int(job.frame["overflow_capacity"])
                or int(job.counts["tile_entries"]) > int(job.frame["tile_list_capacity"])):
            return None
        arrays = dict(job.images)
        if job.planes is not None:
            arrays.update(unpack_planes(job.planes, job.writes, (self.height, self.width)))
        return {name: arrays[name] for name in job.writes}


class _Job(NamedTuple):
    """A frame enqueued: where its results land once the queue has run it."""
    writes: tuple[str, ...]
    images: dict[str, np.ndarray]    # the colour (or coverage) image, as read back
    planes: Optional[np.ndarray]     # the other outputs' int32 planes, as read back
    counts: np.ndarray               # its frame_counts_t
    done: cl.Event                   # its last command: the queue runs in order, so all of it has run then
    frame: np.ndarray                # its frame_params_t, with the capacities it was drawn with
    keep: list[Union[np.ndarray, cl.Buffer]]   # host arrays written without blocking, buffers drawn in place


COLOR = ("color",)


def _image_dtype(variant: Variant, writes: tuple[str, ...]) -> np.dtype:
    """What a frame's image holds: the coverage's int32, or the variant's colour values."""
    return np.dtype(np.int32 if writes == COVERAGE_COUNT else np.uint8 if variant.output == "uint8"
                    else np.float32)


def _output_dtype(variant: Variant, name: str) -> np.dtype:
    """An output's dtype as a Frame holds it."""
    if name == "color":
        return _image_dtype(variant, COLOR)
    return np.dtype(bool) if name == "mask" else np.dtype(PLANES[name][1])


@contextmanager
def _device_errors(renderer: Renderer) -> Iterator[None]:
    """What the OpenCL runtime refuses during a frame (out of resources, say) as one DeviceError line."""
    try:
        yield
    except cl.Error as error:
        raise DeviceError(f"{renderer.scene.name}: {renderer.device.info.name}: {error}") from None
