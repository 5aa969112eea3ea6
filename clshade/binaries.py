"""Program binaries kept on disk by clshade, so that a later process takes a program as the device compiled it,
its work-group functions included, instead of building it again.

PoCL keeps its own cache, keyed by source and options, but a build it finds there still reads the program's LLVM
bitcode back (about 0.04 s a program on this project's machine), and Intel's runtime keeps none. A binary read
back here takes about 0.004 s. Binaries are kept by `clshade warm` (clshade.warm), after the frames that launched
every kernel of the programs: PoCL compiles a kernel's work-group function at its first launch, and a binary
holds what was compiled by then. A frame never keeps one, because PoCL makes a binary by compiling each kernel
once more (0.3-0.6 s a program), which would double a cold first frame.

The folder: the environment variable CLSHADE_CACHE_DIR (empty: no binaries kept), else
`$XDG_CACHE_HOME/clshade/programs`, else `~/.cache/clshade/programs`: one folder a CI job can keep between runs.
A file is named by a hash of everything its binary depends on: the platform and its version, the device, its
version and driver version, the build options and the program's whole source. A file that cannot be read or
that the runtime refuses is built again from source; one that cannot be written is not kept.
"""
from __future__ import annotations

import hashlib
import os
import tempfile
import warnings
from pathlib import Path
from typing import Optional, Sequence

import pyopencl as cl

from clshade.caches import cache_home

CACHE_ENV = "CLSHADE_CACHE_DIR"


def cache_dir() -> Optional[Path]:
    """Where binaries are kept, or None where CLSHADE_CACHE_DIR is set empty."""
    chosen = os.environ.get(CACHE_ENV)
    if chosen is not None:
        return Path(chosen) if chosen else None
    return cache_home() / "programs"


def binary_path(device: cl.Device, source: str, options: Sequence[str]) -> Optional[Path]:
    """The file that holds, or will hold, the binary of `source` built with `options` for `device`."""
    folder = cache_dir()
    if folder is None:
        return None
    platform = device.platform
    key = "\0".join([platform.name, platform.version, device.name, device.version, device.driver_version,
                     " ".join(options), source])
    return folder / f"{hashlib.sha256(key.encode()).hexdigest()[:40]}.bin"


def load(context: cl.Context, device: cl.Device, path: Path, options: Sequence[str]) -> Optional[cl.Program]:
    """The program kept at `path`, built for `device`; None where there is none or the runtime refuses it."""
    try:
        binary = path.read_bytes()
    except OSError:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", cl.CompilerWarning)
            return cl.Program(context, [device], [binary]).build(options=list(options))
    except cl.Error:
        return None


def keep(program: cl.Program, path: Path) -> None:
    """Writes the program's binary to `path` whole or not at all (written aside, then renamed), so that
    processes sharing the folder never read half a file."""
    part = None
    try:
        binary = program.get_info(cl.program_info.BINARIES)[0]
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".part", delete=False) as part:
            part.write(binary)
        os.replace(part.name, path)
    except (cl.Error, OSError):
        if part is not None:
            Path(part.name).unlink(missing_ok=True)
