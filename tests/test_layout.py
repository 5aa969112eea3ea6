"""The seam between host and kernels: the numpy mirrors in clshade/layout.py have the sizes and field offsets of
the kernels' structs, their constants the kernels' values, and the argument names the host binds by are the
ones each kernel declares."""
import uuid

import numpy as np
import pyopencl as cl
import pytest

from clshade import layout
from clshade.device import ComputeDevice, kernel_arguments, kernel_source
from clshade.outputs import OUTPUTS
from clshade.stages import RASTER, stages_of
from clshade.variant import COVERAGE_COUNT, Variant
from scenes import torus_scene

# a build that succeeds with a log is no failure (Intel's compiler logs its vectorizer's remarks)
pytestmark = pytest.mark.filterwarnings("ignore::pyopencl.CompilerWarning")

PROBE = """
#define FIELD(s, f) ((int)((size_t)&((s *)0)->f))
__kernel void probe(__global int *out)
{
    int k = 0;
%s
}
"""


def test_struct_layouts_and_constants_match_the_device(device):
    lines, expected = [], []
    for struct, dtype in layout.STRUCTS.items():
        lines.append(f"    out[k++] = (int)sizeof({struct});")
        expected.append(dtype.itemsize)
        for name in dtype.names:
            lines.append(f"    out[k++] = FIELD({struct}, {name});")
            expected.append(dtype.fields[name][1])
    for name, value in layout.CONSTANTS.items():
        lines.append(f"    out[k++] = {name};")
        expected.append(value)
    source = kernel_source("types.h") + PROBE % "\n".join(lines)
    compute = ComputeDevice(device)
    program = cl.Program(compute.context, source).build()
    out = np.zeros(len(expected), dtype=np.int32)
    buffer = cl.Buffer(compute.context, cl.mem_flags.WRITE_ONLY, out.nbytes)
    program.probe(compute.queue, (1,), None, buffer)
    cl.enqueue_copy(compute.queue, out, buffer)
    assert out.tolist() == expected


VARIANT = Variant.of(torus_scene(), torus_scene(method="phong").shading, "float32")
STAGES = [stage for method in ("flat", "gouraud", "phong")
          for stage in stages_of(Variant.of(torus_scene(), torus_scene(method=method).shading, "float32"))]
SOURCES = sorted({stage.source for stage in STAGES})


@pytest.mark.parametrize("source", SOURCES)
def test_the_argument_names_read_from_the_source_are_the_compilers(device, source):
    """kernel_arguments() reads a kernel's parameters from its source text; the compiler's argument info (built
    with -cl-kernel-arg-info, which the renderer does not use) must name the same ones, in the same order. A
    runtime keeps no argument info in a binary it takes from its own cache (Intel's), so the build is made
    unique."""
    stages = {stage.kernel: stage for stage in STAGES if stage.source == source}
    options = next(iter(stages.values())).options(VARIANT, ("color",))
    compute = ComputeDevice(device)
    program = cl.Program(compute.context, kernel_source(source)).build(
        options + ["-cl-kernel-arg-info", f"-DCLSHADE_UNCACHED={uuid.uuid4().int % 2**62}"])
    for kernel in stages:
        built = cl.Kernel(program, kernel)
        names = tuple(built.get_arg_info(i, cl.kernel_arg_info.NAME) for i in range(built.num_args))
        assert names == kernel_arguments(source, kernel)
        # beyond its frame_params_t a stage passes buffers: at most the raster stage's ten inputs and two outputs
        assert len(names) <= 13


@pytest.mark.parametrize("writes", [COVERAGE_COUNT, ("triangle_id",), ("depth", "mask"), OUTPUTS[1:], OUTPUTS])
def test_every_set_of_outputs_takes_the_colour_frames_arguments(device, writes):
    compute = ComputeDevice(device)
    built = cl.Kernel(compute.program(RASTER.source, RASTER.options(VARIANT, writes)), RASTER.kernel)
    assert built.num_args == len(kernel_arguments(RASTER.source, RASTER.kernel))
