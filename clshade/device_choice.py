"""Which OpenCL device a frame uses.

The rule (also printed by `clshade info`): the device named by `device=` / `--device` / the environment variable
CLSHADE_DEVICE; else, where there is one device, that one; else the fastest of those whose kernels
build and run, by a probe frame measured once per machine and cached (clshade.probe); else (none works) the CPU
device of the newest PoCL, else the first CPU device, else the first device, whose error a frame then reports.
Simulators (Oclgrind, a checker, not a renderer) are used only when named. A name is a device index as
`clshade info` lists it, or a case-insensitive part of "platform version / device name".
"""
from __future__ import annotations

import os
import re
from typing import Optional, Sequence

from clshade.device import DeviceInfo, list_devices
from clshade.errors import DeviceError
from clshade.probe import fastest_working

DEVICE_ENV = "CLSHADE_DEVICE"


def default_device(devices: Sequence[DeviceInfo]) -> DeviceInfo:
    real = [info for info in devices if not info.is_simulator] or list(devices)
    if len(real) > 1:
        fastest = fastest_working(real)
        if fastest is not None:
            return fastest
    cpus = [info for info in real if info.is_cpu]
    if cpus:
        return max(cpus, key=lambda info: (info.pocl_version, -info.index))
    return real[0]


def choose_device(name: Optional[str] = None) -> DeviceInfo:
    """The device `name` selects (see the module docstring), or the default rule's."""
    devices = list_devices()
    if not devices:
        raise DeviceError("no OpenCL device found (pip install pocl-binary-distribution provides a CPU one)")
    name = name if name is not None else os.environ.get(DEVICE_ENV) or None
    if name is None:
        return default_device(devices)
    if re.fullmatch(r"[0-9]+", name.strip()):
        index = int(name)
        if index < len(devices):
            return devices[index]
        raise DeviceError(f"device {index}: no such device (there are {len(devices)}; see `clshade info`)")
    matches = [info for info in devices if name.lower() in info.label.lower()]
    if not matches:
        raise DeviceError(f"device {name!r}: matches no OpenCL device (see `clshade info`)")
    return matches[0]
