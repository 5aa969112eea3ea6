"""Shared fixtures: every kernel test runs on every CPU OpenCL device found (PyPI's PoCL, and Debian's PoCL and
Intel's CPU runtime where installed), so the kernels are checked on each compiler. Oclgrind, a simulator, has its
own test."""
import os
import re

import pytest

from clshade.device import choose_device, list_devices

CPU_DEVICES = [info for info in list_devices() if info.is_cpu and not info.is_simulator]
# opt-in for quick runs (bench/mutants.py): only the device CLSHADE_DEVICE, or else the default rule, picks
if os.environ.get("CLSHADE_TEST_ONE_DEVICE") and CPU_DEVICES:
    chosen = choose_device()
    CPU_DEVICES = [info for info in CPU_DEVICES if info.index == chosen.index]




def short_id(info) -> str:
    version = re.search(r"PoCL [^ ]+", info.platform)
    vendor = re.sub(r"\(R\)|\(TM\)", "", info.platform).split()[0]   # "Intel(R) OpenCL 3.1" -> "Intel"
    return f"{info.index}-{version.group(0).replace(' ', '') if version else vendor}"


@pytest.fixture(params=CPU_DEVICES or [None], ids=[short_id(info) for info in CPU_DEVICES] or ["no-device"])
def device(request):
    if request.param is None:
        pytest.fail("no OpenCL CPU device found: install pocl-binary-distribution")
    return request.param
