"""The numpy mirrors in clshade/layout.py have the sizes and field offsets the kernels' structs have."""
import numpy as np
import pyopencl as cl

from clshade import layout
from clshade.device import ComputeDevice, kernel_source

PROBE = """
#define FIELD(s, f) ((int)((size_t)&((s *)0)->f))
__kernel void probe(__global int *out)
{
    int k = 0;
%s
}
"""


def test_struct_layouts_match_the_device(device):
    lines, expected = [], []
    for struct, dtype in layout.STRUCTS.items():
        lines.append(f"    out[k++] = (int)sizeof({struct});")
        expected.append(dtype.itemsize)
        for name in dtype.names:
            lines.append(f"    out[k++] = FIELD({struct}, {name});")
            expected.append(dtype.fields[name][1])
    source = kernel_source("types.h") + PROBE % "\n".join(lines)
    compute = ComputeDevice(device)
    program = cl.Program(compute.context, source).build()
    out = np.zeros(len(expected), dtype=np.int32)
    buffer = cl.Buffer(compute.context, cl.mem_flags.WRITE_ONLY, out.nbytes)
    program.probe(compute.queue, (1,), None, buffer)
    cl.enqueue_copy(compute.queue, out, buffer)
    assert out.tolist() == expected
