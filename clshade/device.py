"""OpenCL devices, contexts and kernel builds.

Device rule (also printed by `clshade info`): the device named by `device=` / `--device` / the environment
variable CLSHADE_DEVICE, else the CPU device of the newest PoCL (Debian's 3.1 beats PyPI's 3.0 on compute),
else the first CPU device, else the first device; simulators (Oclgrind, a checker, not a renderer) only when
named. A name is a device index as `clshade info` lists it, or a
case-insensitive part of "platform version / device name".
"""
from __future__ import annotations

import os
import re
from collections import OrderedDict
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Optional, Sequence

import pyopencl as cl

from clshade.errors import DeviceError

DEVICE_ENV = "CLSHADE_DEVICE"
KERNEL_DIR_ENV = "CLSHADE_KERNEL_DIR"   # kernel_dir()'s override, for development
PROGRAM_CACHE_SIZE = 64   # built kernels kept per context: a variant is five, and the stages share many


@dataclass(frozen=True)
class DeviceInfo:
    index: int
    device: cl.Device
    platform: str        # platform name and version
    name: str

    @property
    def label(self) -> str:
        return f"{self.platform} / {self.name}"

    @property
    def is_cpu(self) -> bool:
        return bool(self.device.type & cl.device_type.CPU)

    @property
    def pocl_version(self) -> tuple[int, ...]:
        match = re.search(r"PoCL (\d+)\.(\d+)", self.device.platform.version)
        return tuple(int(part) for part in match.groups()) if match else ()

    @property
    def is_simulator(self) -> bool:
        return "oclgrind" in self.platform.lower()

    @property
    def has_fp64(self) -> bool:
        return "cl_khr_fp64" in self.device.extensions.split()


def list_devices() -> list[DeviceInfo]:
    """Every OpenCL device pyopencl sees, numbered in platform then device order."""
    try:
        platforms = cl.get_platforms()
    except cl.Error:
        return []   # the ICD loader found no platform at all
    found = []
    for platform in platforms:
        try:
            devices = platform.get_devices()
        except cl.Error:
            continue
        for device in devices:
            found.append(DeviceInfo(len(found), device, f"{platform.name} {platform.version}".strip(),
                                    device.name.strip()))
    return found


def default_device(devices: Sequence[DeviceInfo]) -> DeviceInfo:
    real = [info for info in devices if not info.is_simulator] or list(devices)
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


def kernel_dir() -> Path:
    """The OpenCL sources: inside the installed package, or the source tree's kernels/.

    A development aid: the environment variable CLSHADE_KERNEL_DIR names a directory of sources used instead
    (bench/mutants.py points it at deliberately broken copies to check that the tests catch them)."""
    override = os.environ.get(KERNEL_DIR_ENV)
    if override:
        if not Path(override).is_dir():
            raise DeviceError(f"{KERNEL_DIR_ENV}={override}: no such directory of kernel sources")
        return Path(override)
    packaged = Path(str(resources.files("clshade"))) / "kernels"
    if packaged.is_dir():
        return packaged
    source_tree = Path(__file__).resolve().parent.parent / "kernels"
    if source_tree.is_dir():
        return source_tree
    raise DeviceError(f"kernel sources not found (looked in {packaged} and {source_tree})")


_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*$', re.MULTILINE)


def kernel_source(file_name: str, _seen: Optional[set[str]] = None) -> str:
    """A kernel source with its local #includes inlined, once each: the text handed to the compiler is then the
    whole program, so every compiler's cache keys on everything the binary depends on."""
    seen = set() if _seen is None else _seen
    seen.add(file_name)
    text = (kernel_dir() / file_name).read_text()

    def inline(match: re.Match) -> str:
        header = match.group(1)
        return "" if header in seen else kernel_source(header, seen)

    return _INCLUDE.sub(inline, text)


class ComputeDevice:
    """One device's context, in-order queue and cache of built programs."""

    def __init__(self, info: DeviceInfo, *, profile: bool = False):
        self.info = info
        self.profile = profile   # profiling events on the queue, for per-stage times (benchmarks)
        self.context = cl.Context([info.device])
        properties = cl.command_queue_properties.PROFILING_ENABLE if profile else 0
        self.queue = cl.CommandQueue(self.context, properties=properties)
        self._kernels: OrderedDict[tuple[str, str, tuple[str, ...]], cl.Kernel] = OrderedDict()
        self.builds = 0   # programs compiled by this device object, for tests and benchmarks

    def kernel(self, file_name: str, kernel_name: str, options: Sequence[str]) -> cl.Kernel:
        """Kernel `kernel_name` of one source built with one set of options (the least recently used go)."""
        key = (file_name, kernel_name, tuple(options))
        if key in self._kernels:
            self._kernels.move_to_end(key)
            return self._kernels[key]
        try:
            program = cl.Program(self.context, kernel_source(file_name)).build(options=list(key[2]))
        except cl.RuntimeError as error:
            raise DeviceError(f"{file_name}: build failed on {self.info.label} with {' '.join(options)}:\n"
                              f"{error}") from None
        self.builds += 1
        self._kernels[key] = cl.Kernel(program, kernel_name)
        if len(self._kernels) > PROGRAM_CACHE_SIZE:
            self._kernels.popitem(last=False)
        return self._kernels[key]
