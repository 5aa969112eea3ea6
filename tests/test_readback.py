"""Reading a frame back (clshade.readback): drawn in place where the device shares the host's memory, copied
otherwise, with the same bits either way."""
from types import SimpleNamespace

import numpy as np
import pytest

from clshade import Renderer
from clshade import readback
from clshade.outputs import OUTPUTS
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
    renderer = Renderer(torus_scene(48).with_options(size=(width, 48)), device=device)
    copied_dtypes, forced = [], []
    real_copy, real_in_place = readback.read_copy, readback.draws_in_place
    monkeypatch.setattr("clshade.renderer.read_copy",
                        lambda queue, array, *rest: copied_dtypes.append(array.dtype) or real_copy(queue, array, *rest))
    monkeypatch.setattr("clshade.renderer.draws_in_place", lambda *args: not forced and real_in_place(*args))
    for dtype in (np.uint8, np.float32):
        copied_dtypes.clear()
        in_place = renderer.render(dtype=dtype, outputs=OUTPUTS)
        if device.device.host_unified_memory:
            # the other outputs' planes are drawn in place, and the colour where its rows are the image's
            assert copied_dtypes == ([] if width == 64 else [np.dtype(dtype)])
        forced.append(True)
        copied = renderer.render(dtype=dtype, outputs=OUTPUTS)
        forced.clear()
        # a frame in place after a copied one: the plan drew into its own buffers in between
        again = renderer.render(dtype=dtype, outputs=OUTPUTS)
        for name in OUTPUTS:
            np.testing.assert_array_equal(in_place[name], copied[name], err_msg=name)
            np.testing.assert_array_equal(again[name], copied[name], err_msg=name)
