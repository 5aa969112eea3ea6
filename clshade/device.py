"""OpenCL devices, contexts and kernel builds. Which device a frame uses by default: clshade.device_choice."""
from __future__ import annotations

import functools
import os
import re
import threading
import warnings
from collections import OrderedDict
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Sequence

import pyopencl as cl

from clshade import binaries
from clshade.constants import PROGRAM_CACHE_SIZE
from clshade.errors import DeviceError

KERNEL_DIR_ENV = "CLSHADE_KERNEL_DIR"   # kernel_dir()'s override, for development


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


def kernel_source(file_name: str, _including: tuple[str, ...] = ()) -> str:
    """A kernel source with its local #includes inlined: the text handed to the compiler is then the whole
    program, so every compiler's cache keys on everything the binary depends on. Each #include is inlined where
    it stands, under the preprocessor conditions around it, and the headers' guards keep one copy of each."""
    if file_name in _including:
        raise DeviceError(f"{file_name}: included by itself, through {' -> '.join(_including)}")
    text = (kernel_dir() / file_name).read_text()
    return _INCLUDE.sub(lambda match: kernel_source(match.group(1), (*_including, file_name)), text)


_COMMENT = re.compile(r"/\*.*?\*/|//[^\n]*", re.DOTALL)


def kernel_arguments(file_name: str, kernel_name: str) -> tuple[str, ...]:
    """The names of a kernel's parameters, in order, as the program's source declares them: the host binds
    arguments by these names (clshade.stages). Read from the source rather than asked of the runtime, because
    building with -cl-kernel-arg-info slows some of PoCL's kernels (tests/test_layout.py holds the two to
    agree)."""
    return _declared_arguments(kernel_dir(), file_name, kernel_name)


@functools.lru_cache(maxsize=None)
def _declared_arguments(folder: Path, file_name: str, kernel_name: str) -> tuple[str, ...]:
    # folder, kernel_dir(), keys the cache only: the program's whole text, #includes inlined, is searched
    text = _COMMENT.sub(" ", kernel_source(file_name))
    match = re.search(r"__kernel\s+void\s+" + re.escape(kernel_name) + r"\s*\(([^)]*)\)", text)
    if match is None:
        raise DeviceError(f"{file_name}: no kernel {kernel_name}")
    return tuple(re.findall(r"(\w+)\s*$", parameter.strip())[0] for parameter in match.group(1).split(","))


ProgramKey = tuple[str, tuple[str, ...]]   # (source file, build options)


class _SharedDevice:
    """One device's context and cache of built programs, shared by every ComputeDevice of that device in this
    process: a program built for one Renderer serves the next without a build (on PoCL, a build found in its
    disk cache still costs a tenth of a second or more). One lock makes the cache safe for renderers in several
    threads."""

    def __init__(self, info: DeviceInfo):
        self.context = cl.Context([info.device])
        self.programs: OrderedDict[ProgramKey, cl.Program] = OrderedDict()
        self.built: dict[ProgramKey, Path] = {}   # built from source here: each one's binary file, not kept yet
        self.lock = threading.Lock()


_SHARED: dict[int, _SharedDevice] = {}
_SHARED_LOCK = threading.Lock()


def _shared(info: DeviceInfo) -> _SharedDevice:
    with _SHARED_LOCK:
        key = info.device.int_ptr
        if key not in _SHARED:
            _SHARED[key] = _SharedDevice(info)
        return _SHARED[key]


class ComputeDevice:
    """One device's in-order queue, over the process's context and cache of built programs for that device.

    The cache holds the programs themselves: a kernel made from a program whose last host reference has gone
    is valid by the specification, but `clRetainProgram` on it (pyopencl's `kernel.program`) is not, and Intel's
    runtime refuses it (INVALID_PROGRAM) where PoCL tolerates it. Renderers make their own kernels from these
    programs. Each ComputeDevice has its own queue, so that one renderer's wait is not another's.
    """

    def __init__(self, info: DeviceInfo, *, profile: bool = False):
        self.info = info
        self.profile = profile   # profiling events on the queue, for per-stage times (benchmarks)
        shared = _shared(info)
        self.context = shared.context
        properties = cl.command_queue_properties.PROFILING_ENABLE if profile else 0
        self.queue = cl.CommandQueue(self.context, properties=properties)
        self._programs, self._built, self._lock = shared.programs, shared.built, shared.lock
        self.builds = 0   # programs compiled from source through this device object, for tests and benchmarks

    def program(self, file_name: str, options: Sequence[str]) -> cl.Program:
        """One source built with one set of options (the least recently used go): this process's, else the
        binary clshade kept (clshade.binaries), else built from source."""
        key = (file_name, tuple(options))
        with self._lock:
            if key in self._programs:
                self._programs.move_to_end(key)
                return self._programs[key]
        source = kernel_source(file_name)
        # a simulator's binaries are not what a device runs: it builds from source
        path = None if self.info.is_simulator else binaries.binary_path(self.info.device, source, key[1])
        program = binaries.load(self.context, self.info.device, path, key[1]) if path else None
        built = program is None
        if built:
            program = self._build(file_name, source, key[1])
        with self._lock:
            self._programs[key] = program
            if built and path is not None:
                self._built[key] = path
            if len(self._programs) > PROGRAM_CACHE_SIZE:
                evicted, _ = self._programs.popitem(last=False)
                self._built.pop(evicted, None)
        return program

    def _build(self, file_name: str, source: str, options: tuple[str, ...]) -> cl.Program:
        try:
            with warnings.catch_warnings():
                # a build that succeeds with a log is no failure: Intel's compiler logs its vectorizer's remarks
                # for every kernel (read them with program.get_build_info(device, BUILD_LOG))
                warnings.simplefilter("ignore", cl.CompilerWarning)
                program = cl.Program(self.context, source).build(options=list(options))
        except cl.RuntimeError as error:
            raise DeviceError(f"{file_name}: build failed on {self.info.label} with {' '.join(options)}:\n"
                              f"{error}") from None
        with self._lock:
            self.builds += 1
        return program

    def keep_binaries(self) -> None:
        """Keeps the binaries (clshade.binaries) of the programs this process built from source and still holds,
        with what their kernels' launches compiled so far. Slow: PoCL compiles every kernel of a program again to
        make its binary (0.3-0.6 s a program), so `clshade warm` keeps them, after its frames, and a frame never
        does."""
        with self._lock:
            kept = [(self._programs[key], path) for key, path in self._built.items() if key in self._programs]
            self._built.clear()
        for program, path in kept:
            binaries.keep(program, path)
