"""Reading a frame back (clshade.readback): drawn in place where the device shares the host's memory, copied
otherwise, with the same bits either way."""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from clshade import Renderer
from clshade import readback
from clshade.outputs import OUTPUTS
from clshade.scene import Camera
from tests.scenes import torus_scene


@pytest.mark.parametrize("shape, dtype", [((7, 5, 3), np.uint8), ((48, 40, 3), np.float32), ((3, 1000), np.int32)])
def test_host_empty_is_a_page_aligned_array_of_the_shape(shape, dtype):
    array = readback.host_empty(shape, dtype)
    assert array.shape == shape and array.dtype == dtype and array.flags.c_contiguous and array.flags.writeable
    assert array.ctypes.data % readback.HOST_ALIGNMENT == 0


def _info(unified: int, align_bits: int = 1024):
    return SimpleNamespace(device=SimpleNamespace(host_unified_memory=unified, mem_base_addr_align=align_bits))


def test_only_contiguous_aligned_arrays_on_a_device_sharing_host_memory_are_drawn_in_place():
    array = readback.host_empty((16, 16, 3), np.float32)
    assert readback.draws_in_place(_info(1), array)
    assert not readback.draws_in_place(_info(0), array)                       # a GPU's own memory
    assert not readback.draws_in_place(_info(1), array[:, :8])                # rows with gaps
    assert not readback.draws_in_place(_info(1), array.reshape(-1)[1:])       # 4 bytes past the alignment
    assert readback.draws_in_place(_info(1, align_bits=8), array.reshape(-1)[1:])
    assert not readback.draws_in_place(_info(1), array[:0])                   # nothing to draw


@pytest.mark.parametrize("width", [64, 61])   # 61: the colour's rows are padded on the device, so it is copied
def test_frames_drawn_in_place_and_copied_have_the_same_bits(device, monkeypatch, width):
    scene = torus_scene(48).with_options(size=(width, 48))
    moved = Camera(eye=(2.0, 1.0, 2.0), target=(0.0, 0.2, 0.0), fov_y=40.0)
    renderer = Renderer(scene, device=device)
    copied, forced = [], []
    real_read, real_in_place = readback.enqueue_read, readback.draws_in_place

    def recording_read(queue, target):
        if target.in_place is None:
            copied.append(target.argument)
        return real_read(queue, target)
    monkeypatch.setattr("clshade.renderer.enqueue_read", recording_read)
    monkeypatch.setattr("clshade.readback.draws_in_place", lambda *args: not forced and real_in_place(*args))
    for dtype in (np.uint8, np.float32):
        copied.clear()
        first = renderer.render(dtype=dtype, outputs=OUTPUTS)
        if device.device.host_unified_memory:
            # the planes are drawn in place, and the colour where its rows are the image's
            assert copied == ([] if width == 64 else ["image"])
        # another view, copied: had the plan kept the first frame's in-place buffers, it would draw into `first`
        forced.append(True)
        renderer.update(camera=moved)
        other = renderer.render(dtype=dtype, outputs=OUTPUTS)
        forced.clear()
        renderer.update(camera=scene.camera)
        again = renderer.render(dtype=dtype, outputs=OUTPUTS)
        fresh = Renderer(dataclasses.replace(scene, camera=moved), device=device).render(dtype=dtype,
                                                                                         outputs=OUTPUTS)
        for name in OUTPUTS:
            np.testing.assert_array_equal(again[name], first[name], err_msg=name)
            np.testing.assert_array_equal(other[name], fresh[name], err_msg=name)
    counts = renderer.coverage_counts()
    forced.append(True)
    np.testing.assert_array_equal(renderer.coverage_counts(), counts)
