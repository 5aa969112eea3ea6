"""A Renderer's device buffers, by the names the kernels give their arguments, and their growth.

The kernels' arguments are bound by name (clshade.stages), so a buffer's name here is the argument's name in
kernels/: object_positions, faces, world, raster_tris, tile_bins, ... Every replacement of a buffer bumps
`generation`, which tells the Renderer that the frame plans holding the old one are stale.
"""
from __future__ import annotations

from typing import Optional

import numpy as np
import pyopencl as cl

from clshade import layout
from clshade.constants import PIXEL_RUN
from clshade.device import ComputeDevice
from clshade.errors import DeviceError
from clshade.packing import PackedMeshes

MF = cl.mem_flags

# device bytes per element, for the memory check before anything is allocated
_PER_PIXEL = 12 + 3 + 4     # the float and 8-bit RGB images and a debug output's int image
_PER_PLANE = 4              # device bytes per pixel of each plane of the per-pixel outputs (clshade.outputs)
_PER_VERTEX = 5 * 16 + 4 + 16   # object and transformed vertices, the mesh index, a lit colour
# faces, object and world face normals, a lit colour, a screen-triangle slot with its word and barycentrics
_PER_TRI = 4 * 16 + layout.raster_tri_dtype.itemsize + 4 + layout.piece_bary_dtype.itemsize


class DeviceBuffers:
    """The buffers of one scene's frames on one device: the scene's (uploaded), each stage's outputs, the
    screen triangles and tile lists (grown when a frame outgrows them) and the output images."""

    def __init__(self, device: ComputeDevice, where: str, meshes: PackedMeshes, region: tuple[int, int],
                 n_tiles: int):
        self.device = device
        self.where = where   # the scene's name, for messages
        self.generation = 0
        self.named: dict[str, cl.Buffer] = {}
        self._images: dict[np.dtype, cl.Buffer] = {}
        self._planes: dict[int, cl.Buffer] = {}
        self.region = region
        n_vertices, n_tris = len(meshes.object_positions), len(meshes.faces)
        self._check_memory(region[0] * region[1], n_vertices, n_tris)
        for name in ("object_positions", "object_normals", "vertex_mesh", "faces", "face_normals"):
            self.upload(name, getattr(meshes, name))
        self.allocate("clip", 16 * n_vertices)
        self.allocate("vertices", layout.shading_vertex_dtype.itemsize * n_vertices)
        self.allocate("tri_normals", 16 * n_tris)
        self.allocate("lit_colors", 16 * max(n_vertices, n_tris))   # Gouraud's per vertex, flat's per triangle
        self.allocate("counts", layout.frame_counts_dtype.itemsize)
        self.allocate("tile_counts", 4 * n_tiles)
        self.allocate("tile_bins", layout.tile_bin_dtype.itemsize * n_tiles)
        self.n_tris = n_tris
        self.size_raster_tris(max(1024, n_tris // 8))
        self.size_tile_lists(4 * (n_tris + n_tiles))   # a first guess, grown by a frame that needs more

    def _check_memory(self, n_pixels: int, n_vertices: int, n_tris: int) -> None:
        """Refuses a frame whose buffers cannot fit the device, before allocating any of them."""
        need = n_pixels * _PER_PIXEL + n_vertices * _PER_VERTEX + n_tris * _PER_TRI
        have = self.device.info.device.global_mem_size
        if need > have:
            raise DeviceError(f"{self.where}: this frame needs about {need / 2**20:.0f} MiB of device memory, "
                              f"{self.device.info.name} has {have / 2**20:.0f} MiB: use a smaller image or mesh")

    def _new(self, nbytes: int, flags: int, hostbuf: Optional[np.ndarray] = None) -> cl.Buffer:
        limit = self.device.info.device.max_mem_alloc_size
        if nbytes > limit:
            # refused here, with a message, rather than by the OpenCL runtime (or not at all)
            raise DeviceError(f"{self.where}: a buffer of {nbytes / 2**20:.0f} MiB exceeds what "
                              f"{self.device.info.name} allocates at once ({limit / 2**20:.0f} MiB): use a smaller "
                              f"image or mesh")
        if hostbuf is None:
            return cl.Buffer(self.device.context, flags, max(nbytes, 16))
        return cl.Buffer(self.device.context, flags | MF.COPY_HOST_PTR, hostbuf=hostbuf)

    def upload(self, name: str, array: np.ndarray) -> None:
        """A read-only buffer of the array's values, replacing `name`'s."""
        array = np.ascontiguousarray(array)
        if array.nbytes == 0:   # OpenCL has no empty buffers; a kernel never reads this one
            array = np.zeros(1, dtype=array.dtype)
        self.named[name] = self._new(array.nbytes, MF.READ_ONLY, array)
        self.generation += 1

    def write(self, name: str, array: np.ndarray, *, blocking: bool = True) -> None:
        """The array's values into `name`'s buffer where they fill it (the frame plans keep it), else a new buffer.
        An empty array leaves the buffer as it is: no kernel reads it. blocking=False only enqueues the copy
        into the buffer, after the commands before it: the array must then live until the queue has run it."""
        array = np.ascontiguousarray(array)
        buffer = self.named.get(name)
        if buffer is not None and array.nbytes == buffer.size:
            cl.enqueue_copy(self.device.queue, buffer, array, is_blocking=blocking)
        elif buffer is None or array.nbytes > 0:
            self.upload(name, array)

    def allocate(self, name: str, nbytes: int) -> None:
        self.named[name] = self._new(nbytes, MF.READ_WRITE)
        self.generation += 1

    # -- growth -------------------------------------------------------------------------------------------

    def size_raster_tris(self, overflow_capacity: int) -> None:
        """Screen-triangle slots: one per triangle, then `overflow_capacity` for clipped triangles' extra pieces."""
        self.overflow_capacity = overflow_capacity
        slots = self.n_tris + overflow_capacity
        self.allocate("raster_tris", layout.raster_tri_dtype.itemsize * slots)
        self.allocate("slot_words", 4 * slots)
        self.allocate("piece_barys", layout.piece_bary_dtype.itemsize * slots)

    def size_tile_lists(self, capacity: int) -> None:
        self.tile_list_capacity = capacity
        self.allocate("tile_lists", 4 * capacity)

    def grow(self, counts: np.ndarray) -> None:
        """Larger buffers for what a frame counted (frame_counts_t) beyond their capacity."""
        if int(counts["tile_entries"]) == np.iinfo(np.int32).max:
            raise DeviceError(f"{self.where}: 2^31 tile entries or more overflow 32-bit indices; use a smaller "
                              f"image or mesh")
        if int(counts["overflow_pieces"]) > self.overflow_capacity:
            self.size_raster_tris(int(counts["overflow_pieces"]) * 2)
        if int(counts["tile_entries"]) > self.tile_list_capacity:
            self.size_tile_lists(int(int(counts["tile_entries"]) * 1.25) + 1024)

    # -- output images ------------------------------------------------------------------------------------

    def image(self, dtype: np.dtype) -> tuple[cl.Buffer, int]:
        """The device image for values of dtype (int32: a debug output), and its row pitch in pixels: a colour
        image's rows are padded to whole runs of pixels, which the shading writes as aligned vectors. Only the
        plans of its own dtype use an image, so making one leaves the generation as it is."""
        width, height = self.region
        channels, pitch = (1, width) if dtype == np.int32 else (3, -(-width // PIXEL_RUN) * PIXEL_RUN)
        if dtype not in self._images:
            self._images[dtype] = self._new(channels * dtype.itemsize * pitch * height, MF.READ_WRITE)
        return self._images[dtype], pitch

    def planes(self, count: int) -> cl.Buffer:
        """The device buffer of `count` planes of per-pixel outputs (one int per pixel of the region each; a
        placeholder where a frame writes none). Like image(), it leaves the generation as it is."""
        if count not in self._planes:
            width, height = self.region
            # _new() refuses, with a message, what the device cannot allocate at once
            self._planes[count] = self._new(count * _PER_PLANE * width * height, MF.READ_WRITE)
        return self._planes[count]
