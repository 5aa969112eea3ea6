"""The Renderer: a scene's buffers on one OpenCL device, and the order of the stages of a frame.

transform (vertices) -> setup (triangles: cull, clip, snap) -> bin (tiles) -> raster (each tile's visibility
buffer) and shade (its pixels), in one kernel -> readback.
"""
from __future__ import annotations

from collections import OrderedDict
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import Callable, Iterator, Optional, Sequence, Union

import numpy as np
import pyopencl as cl
import pyopencl.cltypes

from clshade import layout
from clshade.device import PROGRAM_CACHE_SIZE, ComputeDevice, DeviceInfo, choose_device
from clshade.errors import DeviceError, UsageError
from clshade.meshes import used_bounds
from clshade.scene import Camera, Light, Scene
from clshade.transforms import look_at_rotation, normal_matrix, perspective, translation
from clshade.variant import TILE_H, TILE_W, Variant

GUARD_PX = 2.0 ** 20        # guard band half-width in pixels: snapped coordinates stay below 2^29 grid units
GROUP = 64                  # work-group size of the per-vertex, per-triangle and per-pixel stages
# per-tile work-items hold a tile of depths in private memory: small groups keep a CPU runtime's per-group
# private storage small and give the cores many groups to share
RASTER_GROUP = 4
PIXEL_RUN = 8               # the most pixels shaded at once (Variant.shade_lanes)

MF = cl.mem_flags
# one command of a frame: its stage (None: not timed) and what enqueues it
_Step = tuple[Optional[str], Callable[[cl.CommandQueue], cl.Event]]


def _padded(n: int, group: int = GROUP) -> int:
    return max(group, -(-n // group) * group)


FLOAT32_MAX = float(np.finfo(np.float32).max)
FAR_LIGHT = 1e18   # a point light farther from the eye is moved in to here: same direction, and its squared
                   # distance stays finite in float32 (fast math's lengths square before the root)


def _finite32(values) -> np.ndarray:
    """Values for a float32 buffer: what exceeds float32 saturates at its maximum instead of becoming inf
    (inf * 0 would be NaN in the kernels); a shininess of 1e39 or a light of 1e300 stay what they mean."""
    return np.minimum(np.asarray(values, dtype=np.float64), FLOAT32_MAX)


def _float4(rows: np.ndarray, w: float = 0.0) -> np.ndarray:
    out = np.full((len(rows), 4), w, dtype=np.float32)
    out[:, :3] = rows
    return out


def _same_arguments(new: tuple, old: tuple) -> bool:
    """Whether kernel arguments `new` are those already set: the same buffers (by identity), equal scalars."""
    return len(new) == len(old) and all(
        a is b or (not isinstance(a, cl.MemoryObjectHolder) and type(a) is type(b) and bool(a == b))
        for a, b in zip(new, old))


@contextmanager
def _device_errors(renderer: "Renderer") -> Iterator[None]:
    """What the OpenCL runtime refuses during a frame (out of resources, say) as one DeviceError line."""
    try:
        yield
    except cl.Error as error:
        raise DeviceError(f"{renderer.scene.name}: {renderer.device.info.name}: {error}") from None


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
        from clshade.scenefile import load_scene, validate_built_scene
        # a scene from a file is valid already; one built in code is checked by the file's rules here
        scene = load_scene(scene) if not isinstance(scene, Scene) else validate_built_scene(scene)
        self.scene = scene.with_options(**options) if options else scene
        if isinstance(device, ComputeDevice):
            self.device = device   # shared: its context and built kernels serve several renderers
        else:
            self.device = ComputeDevice(device if isinstance(device, DeviceInfo) else choose_device(device))
        self.n_vertices = sum(len(mesh.positions) for mesh in self.scene.meshes)
        self.n_tris = sum(len(mesh.faces) for mesh in self.scene.meshes)
        self._timeline: list[tuple[str, cl.Event]] = []
        self._kernels: OrderedDict[tuple[str, str, tuple[str, ...]], tuple[cl.Kernel, tuple]] = OrderedDict()
        # each frame's commands, per variant and raster options (which name the output type), with their kernels'
        # arguments set: working them out again every frame took about 100 us of the host's time while the
        # device's threads wanted both cores. Every change of an argument comes with a new buffer, so _buffer()
        # and _empty() drop them all; a kernel two plans share has the same arguments in both, which depend only
        # on the Renderer's state.
        self._plans: dict[tuple, list[_Step]] = {}
        self._steps: list[_Step] = []
        # render()'s options -> their variant, which takes about 20 us to work out from the scene: kept until
        # update() changes the scene
        self._variants: dict[tuple, Variant] = {}
        self._size_frame(crop)
        self._upload_meshes()
        self._upload_view()
        self._upload_lights()

    # -- scene state --------------------------------------------------------------------------------------

    def _buffer(self, array: np.ndarray, flags: int = MF.READ_ONLY) -> cl.Buffer:
        self._plans.clear()
        array = np.ascontiguousarray(array)
        if array.nbytes == 0:   # OpenCL has no empty buffers; a kernel never reads this one
            array = np.zeros(1, dtype=array.dtype)
        return cl.Buffer(self.device.context, flags | MF.COPY_HOST_PTR, hostbuf=array)

    def _empty(self, nbytes: int) -> cl.Buffer:
        self._plans.clear()
        device = self.device.info.device
        if nbytes > device.max_mem_alloc_size:
            # refused here, with a message, rather than by the OpenCL runtime (or not at all)
            raise DeviceError(f"{self.scene.name}: a buffer of {nbytes / 2**20:.0f} MiB exceeds what "
                              f"{self.device.info.name} allocates at once ({device.max_mem_alloc_size / 2**20:.0f} "
                              f"MiB): use a smaller image or mesh")
        return cl.Buffer(self.device.context, MF.READ_WRITE, max(nbytes, 16))

    def _check_memory(self, n_pixels: int) -> None:
        """Refuses a frame whose buffers cannot fit the device, before allocating any of them."""
        per_pixel = 12 + 3 + 4              # float and 8-bit RGB images, the debug outputs' int image
        per_vertex = 4 * 16 + 16 + 16 + 4
        per_tri = 4 * 16 + layout.raster_tri_dtype.itemsize + 4 + layout.piece_bary_dtype.itemsize   # 4: slot word
        need = n_pixels * per_pixel + self.n_vertices * per_vertex + self.n_tris * per_tri
        have = self.device.info.device.global_mem_size
        if need > have:
            raise DeviceError(f"{self.scene.name}: this frame needs about {need / 2**20:.0f} MiB of device "
                              f"memory, {self.device.info.name} has {have / 2**20:.0f} MiB: use a smaller image "
                              f"or mesh")

    def _upload_meshes(self) -> None:
        """Concatenates the meshes, each recentred on its bounding-box centre in float64 (so float32 positions
        stay small), with faces indexing the joined vertex array and carrying their mesh index in .w."""
        positions, normals, vertex_mesh, faces, face_normals = [], [], [], [], []
        self._centres = []
        base = 0
        for index, mesh in enumerate(self.scene.meshes):
            # an unused vertex far away must not coarsen the rest
            low, high = used_bounds(mesh.positions, mesh.faces)
            centre = low * 0.5 + high * 0.5
            self._centres.append(centre)
            positions.append(_float4(mesh.positions - centre, 1.0))
            normals.append(_float4(mesh.vertex_normals))
            vertex_mesh.append(np.full(len(mesh.positions), index, dtype=np.int32))
            face = np.empty((len(mesh.faces), 4), dtype=np.int32)
            face[:, :3] = mesh.faces + base
            face[:, 3] = index
            faces.append(face)
            face_normals.append(_float4(mesh.face_normals))
            base += len(mesh.positions)
        self._positions = self._buffer(np.concatenate(positions))
        self._normals_in = self._buffer(np.concatenate(normals))
        self._vertex_mesh = self._buffer(np.concatenate(vertex_mesh))
        self._faces = self._buffer(np.concatenate(faces))
        self._face_normals = self._buffer(np.concatenate(face_normals))
        vec4 = 16 * self.n_vertices
        self._clip, self._world, self._normals, self._colors = (self._empty(vec4) for _ in range(4))
        self._tri_normals, self._tri_colors = self._empty(16 * self.n_tris), self._empty(16 * self.n_tris)
        self._size_raster_tris(max(1024, self.n_tris // 8))

    def _size_frame(self, crop: Optional[tuple[int, int, int, int]]) -> None:
        from clshade.scenefile import validate_crop
        x0, y0, self.width, self.height = validate_crop(crop, self.scene.output.width, self.scene.output.height)
        self._origin = cl.cltypes.make_int2(x0, y0)
        self._check_memory(self.width * self.height)
        self.tiles_x, self.tiles_y = -(-self.width // TILE_W), -(-self.height // TILE_H)
        n_tiles = self.tiles_x * self.tiles_y
        # one fill zeroes the frame's counters: the overflow area's pieces, then one per tile; the scan then makes
        # these the tile lists' front cursors and writes their back cursors after them
        self._counters = self._empty(4 * (1 + 2 * n_tiles))
        # the tiles' list offsets, then the lists' total and the overflow count, which the host reads in one copy
        self._tile_offsets = self._empty(4 * (n_tiles + 2))
        self._size_tile_lists(4 * (self.n_tris + n_tiles))   # a first guess, grown by a frame that needs more
        self._images: dict[np.dtype, cl.Buffer] = {}

    def update(self, *, camera: Optional[Camera] = None, lights: Optional[Sequence[Light]] = None) -> None:
        """Moves the camera and/or replaces the lights; meshes and programs stay."""
        if camera is not None:
            from clshade.scenefile import validate_camera
            self.scene = replace(self.scene, camera=validate_camera(self.scene.name, camera))
        if lights is not None:
            from clshade.scenefile import validate_lights
            self.scene = replace(self.scene, lights=tuple(validate_lights(self.scene.name, lights)))
        self._variants.clear()
        self._upload_view()
        self._upload_lights()

    def _upload_view(self) -> None:
        cam = self.scene.camera
        eye = np.asarray(cam.eye, dtype=np.float64)
        out = self.scene.output
        projection = perspective(cam.fov_y, out.width / out.height, cam.near, cam.far)
        view_projection = projection @ look_at_rotation(cam)
        xforms = np.zeros(len(self.scene.meshes), dtype=layout.mesh_xform_dtype)
        for index, (mesh, centre) in enumerate(zip(self.scene.meshes, self._centres)):
            # recentred object space -> eye-relative world space, composed in float64
            model = translation(-eye) @ mesh.matrix @ translation(centre)
            xforms[index]["model"] = model[:3]
            xforms[index]["mvp"] = view_projection @ model
            xforms[index]["normal"][:, :3] = normal_matrix(mesh.matrix)
        self._xforms = self._buffer(xforms)

    def _upload_lights(self) -> None:
        eye = np.asarray(self.scene.camera.eye, dtype=np.float64)
        ambient = np.zeros(3)
        direct = []
        for light in self.scene.lights:
            if light.type == "ambient":
                ambient += light.color
                continue
            record = np.zeros((), dtype=layout.light_dtype)
            if light.type == "point":
                offset = np.asarray(light.position, dtype=np.float64) - eye
                distance = np.linalg.norm(offset)
                record["type"] = layout.LIGHT_POINT
                record["position"][:3] = offset * (FAR_LIGHT / distance) if distance > FAR_LIGHT else offset
                record["attenuation"][:3] = _finite32(light.attenuation)
            else:
                direction = np.asarray(light.direction, dtype=np.float64)
                record["type"] = layout.LIGHT_DIRECTIONAL
                record["position"][:3] = direction / np.linalg.norm(direction)
            record["diffuse"][:3] = _finite32(light.diffuse)
            record["specular"][:3] = _finite32(light.specular)
            direct.append(record)
        self.n_lights = len(direct)
        self._lights = self._buffer(np.array(direct, dtype=layout.light_dtype))
        self._upload_materials(ambient)

    def _upload_materials(self, ambient: np.ndarray) -> None:
        """Each mesh's material, its ambient term premultiplied by the ambient lights' sum."""
        materials = np.zeros(len(self.scene.meshes), dtype=layout.material_dtype)
        for index, mesh in enumerate(self.scene.meshes):
            m = mesh.material
            materials[index]["ambient"][:3] = _finite32(np.asarray(m.ka) * ambient)
            materials[index]["kd"][:3] = _finite32(m.kd)
            materials[index]["ks"][:3] = _finite32(m.ks)
            materials[index]["alpha"] = _finite32(m.shininess)
            materials[index]["beta"] = _finite32(m.blinn_shininess)
        self._materials = self._buffer(materials)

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
        output = "uint8" if np.dtype(dtype) == np.uint8 else "float32"
        if np.dtype(dtype) not in (np.dtype(np.uint8), np.dtype(np.float32)):
            raise UsageError(f"dtype: expected numpy.float32 or numpy.uint8, got {np.dtype(dtype)}")
        variant = Variant.of(self.scene, shading, output)
        if variant.precision == "float64" and not self.device.info.has_fp64:
            raise DeviceError(f"precision float64: {self.device.info.label} has no cl_khr_fp64")
        if len(self._variants) >= PROGRAM_CACHE_SIZE:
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
        with _device_errors(self):
            return self._frame(variant, variant.raster_options(), np.uint8 if variant.output == "uint8"
                               else np.float32, (self.height, self.width, 3))

    def coverage_counts(self, **options: object) -> np.ndarray:
        """A debug output: (height, width) int32, how many screen triangles cover each pixel centre, before the
        depth test (a clipped triangle's pieces count one each). A closed mesh with cull="back" covers each
        pixel it hides exactly once, and the triangles around a shared edge never both."""
        return self._debug_frame("COVERAGE_COUNT", options)

    def triangle_ids(self, **options: object) -> np.ndarray:
        """A debug output: (height, width) int32, the triangle drawn at each pixel (numbered across meshes in
        scene order) by a frame with these options, -1 where the background shows."""
        return self._debug_frame("TRIANGLE_IDS", options)

    def _debug_frame(self, output: str, options: dict[str, object]) -> np.ndarray:
        variant = self.variant(**options)
        with _device_errors(self):
            return self._frame(variant, variant.raster_options(output), np.int32, (self.height, self.width))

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

    def _launch(self, stage: str, source: str, name: str, options: Sequence[str], global_size: int,
                local_size: int, *args: object) -> None:
        """Adds kernel `name` of `source` built with `options` to the frame's steps. The Renderer launches
        kernels of its own, made from the device's built programs: a pyopencl kernel keeps its arguments, and
        setting them costs about 4 us each (setup's twenty, 80 us), so they are set again only where one has
        changed."""
        key = (source, name, tuple(options))
        kernel, last_args = self._kernels.pop(key, (None, ()))
        if kernel is None:
            kernel = cl.Kernel(self.device.program(source, options), name)
        if not _same_arguments(args, last_args):
            kernel.set_args(*args)
        self._kernels[key] = (kernel, args)
        if len(self._kernels) > PROGRAM_CACHE_SIZE:
            self._kernels.popitem(last=False)
        self._steps.append((stage, lambda queue: cl.enqueue_nd_range_kernel(queue, kernel, (global_size,),
                                                                             (local_size,))))

    def _record(self, stage: str, event: cl.Event) -> None:
        if self.device.profile:
            self._timeline.append((stage, event))

    def _plan(self, variant: Variant, raster_options: list[str], image_buffer: cl.Buffer, pitch: int) -> list[_Step]:
        """The frame's commands up to the readback, made once and kept until a buffer changes."""
        key = (variant, tuple(raster_options))
        if key not in self._plans:
            if len(self._plans) >= PROGRAM_CACHE_SIZE:   # as many as the variants they were made for
                self._plans.clear()
            self._steps = []
            self._transform(variant)
            self._setup(variant)
            self._bin(variant)
            self._raster(raster_options, image_buffer, pitch)
            self._plans[key] = self._steps
        return self._plans[key]

    def _frame(self, variant: Variant, raster_options: list[str], dtype: type,
               shape: tuple[int, ...]) -> np.ndarray:
        """Enqueues a frame's stages and the readback of its image (`shape` values of `dtype`, as the raster
        stage's build options make it) without waiting on the device in between: the clipped-triangle overflow
        and the tile lists are sized by their last frame's need, and their counts come back with the image. A
        frame that outgrew either is drawn again, larger."""
        image_buffer, pitch = self._image_buffer(np.dtype(dtype))
        while True:
            self._timeline = []
            queue, n_tiles = self.device.queue, self.tiles_x * self.tiles_y
            for stage, enqueue in self._plan(variant, raster_options, image_buffer, pitch):
                event = enqueue(queue)
                if stage:
                    self._record(stage, event)
            result = np.empty(shape, dtype=dtype)
            # the image first, then the counts, none blocking: the host wakes once, when the in-order queue has
            # run everything (waking for the counts before the image's copy cost 0.25 ms of every frame)
            if pitch == self.width:
                self._record("readback", cl.enqueue_copy(queue, result, image_buffer, is_blocking=False))
            else:
                row_bytes = result.nbytes // self.height
                self._record("readback", cl.enqueue_copy(
                    queue, result, image_buffer, buffer_origin=(0, 0), host_origin=(0, 0),
                    region=(row_bytes, self.height), buffer_pitches=(row_bytes // self.width * pitch,),
                    host_pitches=(row_bytes,), is_blocking=False))
            counts = np.empty(2, dtype=np.int32)   # the tile lists' total, the overflow area's pieces
            cl.enqueue_copy(queue, counts, self._tile_offsets, src_offset=4 * n_tiles, is_blocking=False).wait()
            tile_entries, overflow = int(counts[0]), int(counts[1])
            if overflow <= self._overflow_capacity and tile_entries <= self._tile_list_capacity:
                return result
            if tile_entries == np.iinfo(np.int32).max:
                raise DeviceError(f"{self.scene.name}: 2^31 tile entries or more overflow 32-bit indices; use a "
                                  f"smaller image or mesh")
            self._grow(overflow, tile_entries)

    def _grow(self, overflow: int, tile_entries: int) -> None:
        if overflow > self._overflow_capacity:
            self._size_raster_tris(overflow * 2)
        if tile_entries > self._tile_list_capacity:
            self._size_tile_lists(int(tile_entries * 1.25) + 1024)

    def _size_raster_tris(self, overflow_capacity: int) -> None:
        """Screen-triangle slots: one per triangle, then `overflow_capacity` for clipped triangles' extra pieces."""
        self._overflow_capacity = overflow_capacity
        slots = self.n_tris + overflow_capacity
        self._raster_tris = self._empty(layout.raster_tri_dtype.itemsize * slots)
        self._slot_words = self._empty(4 * slots)
        self._piece_barys = self._empty(layout.piece_bary_dtype.itemsize * slots)

    def _size_tile_lists(self, capacity: int) -> None:
        self._tile_list_capacity = capacity
        self._tile_lists = self._empty(4 * capacity)

    def _image_buffer(self, dtype: np.dtype) -> tuple[cl.Buffer, int]:
        """The device image for values of dtype (int32: a debug output), and its row pitch in pixels: a colour
        image's rows are padded to whole runs of 8 pixels, which the shading writes as aligned vectors."""
        channels, pitch = (1, self.width) if dtype == np.int32 else (3, -(-self.width // PIXEL_RUN) * PIXEL_RUN)
        if dtype not in self._images:
            self._images[dtype] = self._empty(channels * dtype.itemsize * pitch * self.height)
        return self._images[dtype], pitch

    def _raster(self, raster_options: list[str], image_buffer: cl.Buffer, pitch: int) -> None:
        """Rasterization and shading, tile by tile, into the image (or a debug output)."""
        n_tiles = self.tiles_x * self.tiles_y
        background = cl.cltypes.make_float4(*self.scene.output.background, 0.0)
        self._launch("raster+shade", "raster.cl", "rasterize_tiles", raster_options, _padded(n_tiles, RASTER_GROUP),
                     RASTER_GROUP, self._raster_tris, self._piece_barys, self._tile_offsets, self._counters,
                     self._tile_lists, np.int32(self._tile_list_capacity), np.int32(self.width),
                     np.int32(self.height), np.int32(self.tiles_x), np.int32(n_tiles), self._faces, self._world,
                     self._normals, self._colors, self._tri_normals, self._tri_colors, self._materials, self._lights,
                     np.int32(self.n_lights), background, image_buffer, np.int32(pitch))

    def _transform(self, variant: Variant) -> None:
        self._launch("transform", "transform.cl", "transform_vertices", variant.transform_options(),
                     _padded(self.n_vertices), GROUP, np.int32(self.n_vertices), self._positions, self._normals_in,
                     self._vertex_mesh, self._xforms, self._clip, self._world, self._normals)
        if variant.method == "gouraud":
            self._light(variant, "light_vertices", self.n_vertices, self._world, self._normals, self._vertex_mesh,
                        self._colors)

    def _light(self, variant: Variant, name: str, n_points: int, *buffers: cl.Buffer) -> None:
        """light.cl's kernel `name` over n_points, shade_lanes of them per work-item: the point buffers, the
        materials and lights, then the colour buffer (buffers[-1])."""
        work_items = -(-n_points // variant.shade_lanes)
        self._launch("light", "light.cl", name, variant.light_options(), _padded(work_items), GROUP,
                     np.int32(n_points), *buffers[:-1], self._materials, self._lights, np.int32(self.n_lights),
                     buffers[-1])

    def _setup(self, variant: Variant) -> None:
        """Triangle setup, which also counts each screen triangle in the tiles it may cover."""
        out = self.scene.output
        guard_x, guard_y = GUARD_PX / (out.width / 2.0), GUARD_PX / (out.height / 2.0)
        counters, nbytes = self._counters, 4 * (1 + self.tiles_x * self.tiles_y)
        self._steps.append((None, lambda queue: cl.enqueue_fill_buffer(queue, counters, np.int32(0), 0, nbytes)))
        self._launch("setup", "setup.cl", "setup_triangles", variant.setup_options(), _padded(self.n_tris), GROUP,
                     np.int32(self.n_tris), self._faces, self._clip, self._face_normals, self._xforms,
                     np.int32(out.width), np.int32(out.height), self._origin, np.int32(self.width),
                     np.int32(self.height), np.int32(self.tiles_x), np.float32(guard_x), np.float32(guard_y),
                     self._raster_tris, self._slot_words, self._piece_barys, np.int32(self._overflow_capacity),
                     self._counters, self._tri_normals)
        if variant.method == "flat":
            self._light(variant, "light_triangles", self.n_tris, self._faces, self._world, self._tri_normals,
                        self._tri_colors)

    def _bin(self, variant: Variant) -> None:
        """Offsets from setup's tile counts by a scan on the device, then the lists: no round trip to the host."""
        n_tiles = self.tiles_x * self.tiles_y
        self._launch("bin", "bin.cl", "scan_tile_counts", variant.bin_options(), 1, 1, np.int32(n_tiles),
                     self._counters, self._tile_offsets)
        self._launch("bin", "bin.cl", "bin_triangles", variant.bin_options(),
                     _padded(self.n_tris + self._overflow_capacity), GROUP, self._raster_tris, self._slot_words,
                     np.int32(self.n_tris), np.int32(self._overflow_capacity), np.int32(self.width),
                     np.int32(self.height), np.int32(self.tiles_x), np.int32(n_tiles), self._counters,
                     self._tile_lists, np.int32(self._tile_list_capacity))
