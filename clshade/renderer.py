"""The Renderer: a scene kept on one OpenCL device for repeated frames. The stages are clshade.stages', the
buffers clshade.buffers'; this is the facade over them, and the loop that reads a frame back."""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Iterator, Optional, Sequence, Union

import numpy as np
import pyopencl as cl

from clshade import layout
from clshade.buffers import DeviceBuffers
from clshade.constants import GUARD_PX, PLAN_CACHE_SIZE, TILE_H, TILE_W, VARIANT_CACHE_SIZE
from clshade.device import ComputeDevice, DeviceInfo
from clshade.device_choice import choose_device
from clshade.errors import DeviceError, UsageError
from clshade.packing import pack_lights, pack_materials, pack_meshes, pack_xforms
from clshade.scene import Camera, Light, Scene
from clshade.scenefile import load_scene, validate_built_scene, validate_camera, validate_crop, validate_lights
from clshade.stages import Plan, make_plan
from clshade.variant import Variant

class Renderer:
    """Keeps a scene on one device for repeated frames: context, compiled programs and buffers.

    `Renderer(scene)` uploads the meshes once; `update(camera=..., lights=...)` changes the view or the lights
    without touching them; `render()` draws a frame. crop=(x0, y0, width, height) draws only that rectangle of
    the image (pixel for pixel the full frame's), e.g. for a quick probe at full resolution. device: a
    name or DeviceInfo (see clshade.device), or a ComputeDevice to share with other renderers.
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
        # render()'s options -> their variant; (variant, debug output) -> the frame's plan
        self._variants: dict[tuple, Variant] = {}
        self._plans: dict[tuple[Variant, Optional[str]], Plan] = {}
        self._upload_view_and_lights()

    def update(self, *, camera: Optional[Camera] = None, lights: Optional[Sequence[Light]] = None) -> None:
        """Moves the camera and/or replaces the lights; meshes and programs stay."""
        if camera is not None:
            self.scene = replace(self.scene, camera=validate_camera(self.scene.name, camera))
        if lights is not None:
            self.scene = replace(self.scene, lights=tuple(validate_lights(self.scene.name, lights)))
        self._variants.clear()   # the lights choose the specialized kernels
        self._upload_view_and_lights()

    def _upload_view_and_lights(self) -> None:
        self.buffers.write("xforms", pack_xforms(self.scene, self._centres))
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
        shading = self.scene.with_options(**options).shading
        if np.dtype(dtype) not in (np.dtype(np.uint8), np.dtype(np.float32)):
            raise UsageError(f"dtype: expected numpy.float32 or numpy.uint8, got {np.dtype(dtype)}")
        variant = Variant.of(self.scene, shading, "uint8" if np.dtype(dtype) == np.uint8 else "float32")
        if variant.precision == "float64" and not self.device.info.has_fp64:
            raise DeviceError(f"precision float64: {self.device.info.label} has no cl_khr_fp64")
        if len(self._variants) >= VARIANT_CACHE_SIZE:
            self._variants.clear()
        self._variants[key] = variant
        return variant

    def render(self, *, method: Optional[str] = None, model: Optional[str] = None,
               dtype: type = np.float32, **options: object) -> np.ndarray:
        """Draws one frame.

        Returns (height, width, 3): float32 linear RGB in [0, 1], or with dtype=numpy.uint8 the PNG's 8-bit
        values. Keyword options override the scene's `[shading]` table for this frame (cull, precision, math,
        renormalize, kernels).
        """
        if "size" in options:
            raise UsageError("size: a Renderer draws one size; make a Renderer of scene.with_options(size=...)")
        variant = self.variant(dtype=dtype, method=method, model=model, **options)
        return self._frame(variant, None, (self.height, self.width, 3))

    def coverage_counts(self, **options: object) -> np.ndarray:
        """A debug output: (height, width) int32, how many screen triangles cover each pixel centre, before the
        depth test (a clipped triangle's pieces count one each). A closed mesh with cull="back" covers each
        pixel it hides exactly once, and the triangles around a shared edge never both."""
        return self._frame(self.variant(**options), "COVERAGE_COUNT", (self.height, self.width))

    def triangle_ids(self, **options: object) -> np.ndarray:
        """A debug output: (height, width) int32, the triangle drawn at each pixel (numbered across meshes in
        scene order) by a frame with these options, -1 where the background shows."""
        return self._frame(self.variant(**options), "TRIANGLE_IDS", (self.height, self.width))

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
        return frame

    def _plan(self, variant: Variant, debug_output: Optional[str]) -> Plan:
        """The frame's plan, made again where a buffer it holds was replaced."""
        key = (variant, debug_output)
        plan = self._plans.get(key)
        if plan is None or plan.generation != self.buffers.generation:
            if len(self._plans) >= PLAN_CACHE_SIZE:
                self._plans.clear()
            image, pitch = self.buffers.image(_image_dtype(variant, debug_output))
            plan = make_plan(self.device, variant, debug_output, self._frame_params(pitch), self.buffers.named,
                             image, self.buffers.generation)
            self._plans[key] = plan
        return plan

    def _frame(self, variant: Variant, debug_output: Optional[str], shape: tuple[int, ...]) -> np.ndarray:
        """Enqueues a frame's stages and the readback of its image without waiting on the device in between:
        the clipped-triangle overflow and the tile lists are sized by their last frame's need, and the frame's
        counts come back with the image. A frame that outgrew either is drawn again, larger."""
        dtype = _image_dtype(variant, debug_output)
        with _device_errors(self):
            while True:
                plan = self._plan(variant, debug_output)
                result = self._enqueue(plan, np.empty(shape, dtype=dtype))
                counts = np.empty((), dtype=layout.frame_counts_dtype)
                # the image's copy first, then the counts', none blocking: the host wakes once, when the in-order
                # queue has run everything
                cl.enqueue_copy(self.device.queue, counts, self.buffers.named["counts"], is_blocking=False).wait()
                if self.buffers.fits(counts):
                    return result
                self.buffers.grow(counts)

    def _enqueue(self, plan: Plan, result: np.ndarray) -> np.ndarray:
        """The plan's steps and the copy of its image into `result`, all enqueued."""
        queue = self.device.queue
        self._timeline = []
        for stage, enqueue in plan.steps:
            event = enqueue(queue)
            if stage and self.device.profile:
                self._timeline.append((stage, event))
        if plan.row_pitch == self.width:
            copy = cl.enqueue_copy(queue, result, plan.image, is_blocking=False)
        else:
            row_bytes = result.nbytes // self.height
            copy = cl.enqueue_copy(queue, result, plan.image, buffer_origin=(0, 0), host_origin=(0, 0),
                                   region=(row_bytes, self.height),
                                   buffer_pitches=(row_bytes // self.width * plan.row_pitch,),
                                   host_pitches=(row_bytes,), is_blocking=False)
        if self.device.profile:
            self._timeline.append(("readback", copy))
        return result


def _image_dtype(variant: Variant, debug_output: Optional[str]) -> np.dtype:
    """What a frame's image holds: a debug output's int32, or the variant's colour values."""
    return np.dtype(np.int32 if debug_output else np.uint8 if variant.output == "uint8" else np.float32)


@contextmanager
def _device_errors(renderer: Renderer) -> Iterator[None]:
    """What the OpenCL runtime refuses during a frame (out of resources, say) as one DeviceError line."""
    try:
        yield
    except cl.Error as error:
        raise DeviceError(f"{renderer.scene.name}: {renderer.device.info.name}: {error}") from None
