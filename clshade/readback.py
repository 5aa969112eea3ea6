"""Where a frame's arrays land on the host. A device that shares the host's memory (a CPU's OpenCL runtime) draws
straight into the array the caller gets, through a buffer made on that array (CL_MEM_USE_HOST_PTR), which a map
then hands back to the host: no copy of the image. Any other device (a GPU's memory is its own), or an array the
device cannot use where it lies, is copied into from the device's own buffer. (An integrated GPU that reports
shared memory draws in place too, as its vendors advise.)"""
from __future__ import annotations

from typing import NamedTuple, Optional

import numpy as np
import pyopencl as cl

from clshade.device import ComputeDevice, DeviceInfo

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


class HostTarget(NamedTuple):
    """Where one of a frame's device outputs lands on the host."""
    argument: str                   # the kernels' argument that writes it: "image" or "planes"
    array: np.ndarray               # what the caller gets
    own: cl.Buffer                  # the plan's device buffer for it, copied from where it is not drawn in place
    row_pitch: Optional[int]        # of `own`, in elements, where its rows are longer than the array's
    in_place: Optional[cl.Buffer]   # a buffer that is `array`'s memory, where the device draws there


def host_target(device: ComputeDevice, argument: str, array: np.ndarray, own: cl.Buffer,
                row_pitch: Optional[int] = None) -> HostTarget:
    """`array` as the destination of the output `own` holds: drawn in place where the device can write it where
    it lies and the rows are the array's (the shading writes whole runs of pixels past a padded row's end)."""
    if row_pitch is not None and row_pitch == array.shape[1]:
        row_pitch = None
    in_place = (cl.Buffer(device.context, cl.mem_flags.WRITE_ONLY | cl.mem_flags.USE_HOST_PTR, hostbuf=array)
                if row_pitch is None and draws_in_place(device.info, array) else None)
    return HostTarget(argument, array, own, row_pitch, in_place)


def draws_in_place(info: DeviceInfo, array: np.ndarray) -> bool:
    """Can the device write `array` where it lies: it shares the host's memory, and the array is one run of
    memory aligned as the device's buffers are."""
    device = info.device
    return (bool(device.host_unified_memory) and array.flags.c_contiguous and array.nbytes > 0
            and array.ctypes.data % max(1, device.mem_base_addr_align // 8) == 0)


def enqueue_read(queue: cl.CommandQueue, target: HostTarget) -> list[cl.Event]:
    """Enqueues what puts the output into the target's array, not blocking: the array holds it once the last of
    the returned events has run. Drawn in place, that is the map that hands the memory back to the host and its
    unmap (the map was for reading, so the unmap writes nothing back); else the copy, without the rows' padding."""
    if target.in_place is not None:
        mapped, mapping = cl.enqueue_map_buffer(queue, target.in_place, cl.map_flags.READ, 0,
                                                (target.array.nbytes,), np.uint8, is_blocking=False)
        return [mapping, mapped.base.release(queue)]
    array, height = target.array, target.array.shape[0]
    if target.row_pitch is None:
        return [cl.enqueue_copy(queue, array, target.own, is_blocking=False)]
    row_bytes = array.nbytes // height
    buffer_row_bytes = row_bytes // array.shape[1] * target.row_pitch
    return [cl.enqueue_copy(queue, array, target.own, buffer_origin=(0, 0), host_origin=(0, 0),
                            region=(row_bytes, height), buffer_pitches=(buffer_row_bytes,), host_pitches=(row_bytes,),
                            is_blocking=False)]
