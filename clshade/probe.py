"""Whether clshade's kernels build and run on a device, and how fast: one small frame per device, measured once
per machine and kept in a cache file, from which the default device is chosen (the fastest that works).

A probe runs in a child process (`python -m clshade.probe_frame INDEX LABEL REPORT`): a runtime that crashes or hangs on
the kernels then costs the probe, never the caller. It draws the built-in scene at PROBE_SIZE with Phong shading
(the stage that costs most, and the largest program to build) and reports the time from `Renderer()` to the first
image (builds included) and the median of PROBE_FRAMES further frames (timed by clshade.timing, as the
benchmarks time them); then it holds every shading method of a small scene to the float64 reference (ids and
colour), so a device that draws a wrong picture does not "work".

The cache (`$XDG_CACHE_HOME/clshade/devices.json`, else `~/.cache/clshade/devices.json`) is keyed on the
device's platform, name and driver version, clshade's version and a hash of the kernel sources and the host
package, so a new driver, release or fix is measured again; `clshade info --probe` measures every device again.
Only what a child measured is kept there: a time-out or a crash is that process's answer only.
"""
from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path
from typing import Optional, Sequence

from clshade.caches import cache_home, read_json, source_hash, write_json
from clshade.device import DeviceInfo, kernel_dir

PROBE_SIZE = (1280, 720)   # large enough for the raster stage to rank devices as full frames do
PROBE_FRAMES = 5
PROBE_TIMEOUT_S = 180   # a cold build on a slow runtime takes seconds; a hang is cut off here


@dataclass(frozen=True)
class Probe:
    works: bool
    first_frame_s: Optional[float] = None   # Renderer() to the first image, the kernels' builds included
    frame_ms: Optional[float] = None        # median of PROBE_FRAMES frames after the first
    error: Optional[str] = None             # why it does not work, one line

    def __str__(self) -> str:
        if not self.works:
            return f"kernels fail: {self.error}"
        return (f"kernels build and run: {PROBE_SIZE[0]}x{PROBE_SIZE[1]} Phong frame {self.frame_ms:.1f} ms, "
                f"first frame {self.first_frame_s:.2f} s")


def cache_path() -> Path:
    return cache_home() / "devices.json"


def _code_hash() -> str:
    """The kernel sources' and the host package's: a fix in either is measured again."""
    return source_hash(kernel_dir(), (".cl", ".h")) + source_hash(Path(__file__).resolve().parent, (".py",))


@functools.lru_cache(maxsize=1)
def _version() -> str:
    try:
        return metadata.version("clshade")
    except metadata.PackageNotFoundError:
        return "source"


def probe_key(info: DeviceInfo) -> str:
    return (f"{info.label} | driver {info.device.driver_version.strip()} | clshade {_version()} | "
            f"code {_code_hash()}")


# this process's results, whatever the cache file could keep: a probe is measured once per process at most
_RESULTS: dict[str, Probe] = {}


def _from_entry(entry: object) -> Optional[Probe]:
    """A cache entry as a Probe, or None where it is not one (an older shape, a hand edit)."""
    if not isinstance(entry, dict) or set(entry) != {"works", "first_frame_s", "frame_ms", "error"}:
        return None
    result = Probe(**entry)
    numbers = (result.first_frame_s, result.frame_ms)
    if result.works and all(isinstance(value, (int, float)) and value > 0 for value in numbers):
        return result
    if result.works is False and isinstance(result.error, str):
        return result
    return None


def probe(info: DeviceInfo, *, refresh: bool = False) -> Probe:
    """The device's probe, from this process's results, the cache file, or measured now (refresh: measured now
    in any case)."""
    key = probe_key(info)
    if not refresh:
        known = _RESULTS.get(key) or _from_entry(read_json(cache_path()).get(key))
        if known is not None:
            _RESULTS[key] = known
            return known
    result, lasting = _measure_in_child(info)
    _RESULTS[key] = result
    if lasting:
        cached = read_json(cache_path())   # another process may have added devices meanwhile
        cached[key] = asdict(result)
        write_json(cache_path(), cached)
    return result


def _measure_in_child(info: DeviceInfo) -> tuple[Probe, bool]:
    """The probe, and whether it is the device's lasting answer: only what the child measured and reported is
    kept in the cache file; a time-out, a crash or a child that could not start may be the moment's (a loaded
    machine, the memory killer), so they are measured again by the next process."""
    with tempfile.TemporaryDirectory(prefix="clshade-probe-") as directory:
        report = Path(directory) / "probe.json"
        command = [sys.executable, "-m", "clshade.probe_frame", str(info.index), info.label, str(report)]
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=PROBE_TIMEOUT_S,
                                  env={**os.environ, "CLSHADE_DEVICE": str(info.index)})
        except subprocess.TimeoutExpired:
            return Probe(False, error=f"no frame within {PROBE_TIMEOUT_S} s"), False
        except OSError as error:
            return Probe(False, error=f"cannot start {sys.executable}: {error}"), False
        if done.returncode == 0 and report.is_file():
            try:
                result = _from_entry(json.loads(report.read_text()))
            except ValueError:
                result = None
            if result is not None:
                return result, True
    if done.returncode < 0:
        return Probe(False, error=f"the OpenCL runtime crashed (signal {-done.returncode})"), False
    last = (done.stderr.strip().splitlines() or ["no output"])[-1]
    return Probe(False, error=f"exit code {done.returncode}: {last}"), False


def fastest_working(devices: Sequence[DeviceInfo]) -> Optional[DeviceInfo]:
    """The device whose probe frame is fastest among those whose kernels build and run; None if none does."""
    working = [(result.frame_ms, info.index, info) for info in devices
               for result in [probe(info)] if result.works and result.frame_ms is not None]
    return min(working)[2] if working else None
