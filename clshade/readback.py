"""Where a frame's arrays land on the host. A device that shares the host's memory (a CPU's OpenCL runtime) draws
straight into the array the caller gets, through a buffer made on that array (CL_MEM_USE_HOST_PTR), which a map
then hands back to the host: no copy of the image. Any other device (a GPU's memory is its own), or an array the
device cannot use where it lies, is copied into from the device's own buffer."""
from __future__ import annotations

from typing import Optional

import numpy as np
import pyopencl as cl

from clshade.device import DeviceInfo

# A page: Intel's CPU runtime draws in place only into page-aligned memory, PoCL into less (its
# mem_base_addr_align); elsewhere such a buffer is a copy of the array, correct but no faster.
HOST_ALIGNMENT = 4096


def host_empty(shape: tuple[int, ...], dtype: np.dtype) -> np.ndarray:
    """np.empty(shape, dtype), its first byte on a page boundary."""
    dtype = np.dtype(dtype)
    nbytes = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
    raw = np.empty(nbytes + HOST_ALIGNMENT, dtype=np.uint8)
    skip = -raw.ctypes.data % HOST_ALIGNMENT
    return raw[skip:skip + nbytes].view(dtype).reshape(shape)


def draws_in_place(info: DeviceInfo, array: np.ndarray) -> bool:
    """Can the device write `array` where it lies: it shares the host's memory, and the array is one run of
    memory aligned as the device's buffers are."""
    device = info.device
    return (bool(device.host_unified_memory) and array.flags.c_contiguous and array.nbytes > 0
            and array.ctypes.data % max(1, device.mem_base_addr_align // 8) == 0)


def in_place_buffer(context: cl.Context, array: np.ndarray) -> cl.Buffer:
    """A device buffer that is `array`'s memory: what a kernel writes there is the array's once read_in_place()
    has run."""
    return cl.Buffer(context, cl.mem_flags.WRITE_ONLY | cl.mem_flags.USE_HOST_PTR, hostbuf=array)


def read_in_place(queue: cl.CommandQueue, buffer: cl.Buffer, nbytes: int) -> cl.Event:
    """Enqueues the map that hands an in-place buffer's memory back to the host, and its unmap (the map was for
    reading, so the unmap writes nothing back): the array holds the kernels' values once the returned event has
    run. Neither blocks."""
    mapped, _ = cl.enqueue_map_buffer(queue, buffer, cl.map_flags.READ, 0, (nbytes,), np.uint8,
                                      is_blocking=False)
    return mapped.base.release(queue)


def read_copy(queue: cl.CommandQueue, array: np.ndarray, buffer: cl.Buffer, row_pitch: Optional[int] = None
              ) -> cl.Event:
    """Enqueues the copy of `buffer` into `array` (its rows `row_pitch` elements apart in the buffer, where that is
    not the array's width), not blocking."""
    if row_pitch is None or row_pitch == array.shape[1]:
        return cl.enqueue_copy(queue, array, buffer, is_blocking=False)
    height, width = array.shape[:2]
    row_bytes = array.nbytes // height
    return cl.enqueue_copy(queue, array, buffer, buffer_origin=(0, 0), host_origin=(0, 0), region=(row_bytes, height),
                           buffer_pitches=(row_bytes // width * row_pitch,), host_pitches=(row_bytes,),
                           is_blocking=False)
