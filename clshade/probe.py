"""Whether clshade's kernels build and run on a device, and how fast: one small frame per device, measured once
per machine and kept in a cache file, from which the default device is chosen (the fastest that works).

A probe runs in a child process (`python -m clshade.probe INDEX LABEL`): a runtime that crashes or hangs on the
kernels then costs the probe, never the caller. It draws the built-in scene at PROBE_SIZE with Phong shading
(the stage that costs most, and the largest program to build) and reports the time from `Renderer()` to the first
image (builds included) and the median of PROBE_FRAMES further frames.

The cache (`$XDG_CACHE_HOME/clshade/devices.json`, else `~/.cache/clshade/devices.json`) is keyed on the
device's platform, name and driver version, clshade's version and a hash of the kernel sources, so a new driver,
release or kernel is measured again; `clshade info --probe` measures every device again.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from importlib import metadata
from pathlib import Path
from typing import Optional, Sequence

from clshade.device import DeviceInfo, kernel_dir

PROBE_SIZE = (320, 240)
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
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "clshade" / "devices.json"


def _kernels_hash() -> str:
    return _hash_of(kernel_dir())


@functools.lru_cache(maxsize=8)   # a Renderer made without a device asks each time: read the sources once
def _hash_of(directory: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(directory.iterdir()):
        if path.suffix in (".cl", ".h"):
            digest.update(path.name.encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


@functools.lru_cache(maxsize=1)
def _version() -> str:
    try:
        return metadata.version("clshade")
    except metadata.PackageNotFoundError:
        return "source"


def probe_key(info: DeviceInfo) -> str:
    return (f"{info.label} | driver {info.device.driver_version.strip()} | clshade {_version()} | "
            f"kernels {_kernels_hash()}")


def _read_cache() -> dict:
    try:
        cached = json.loads(cache_path().read_text())
        return cached if isinstance(cached, dict) else {}
    except (OSError, ValueError):
        return {}   # none yet, or unreadable: measure again


def _write_cache(cached: dict) -> None:
    path = cache_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        # written aside and renamed: a reader in another process sees the old file or the new one, whole
        with tempfile.NamedTemporaryFile("w", dir=path.parent, delete=False, suffix=".tmp") as out:
            json.dump(cached, out, indent=1, sort_keys=True)
        os.replace(out.name, path)
    except OSError:
        pass   # a read-only home: the probe is measured again next time, nothing else is lost


def probe(info: DeviceInfo, *, refresh: bool = False) -> Probe:
    """The device's probe, from the cache or measured now (refresh: measured now in any case)."""
    key = probe_key(info)
    cached = _read_cache()
    if not refresh and isinstance(cached.get(key), dict):
        try:
            return Probe(**cached[key])
        except TypeError:
            pass   # an entry of another shape: measure again
    result = _measure_in_child(info)
    cached = _read_cache()   # another process may have added devices meanwhile
    cached[key] = asdict(result)
    _write_cache(cached)
    return result


def _measure_in_child(info: DeviceInfo) -> Probe:
    command = [sys.executable, "-m", "clshade.probe", str(info.index), info.label]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=PROBE_TIMEOUT_S,
                              env={**os.environ, "CLSHADE_DEVICE": str(info.index)})
    except subprocess.TimeoutExpired:
        return Probe(False, error=f"no frame within {PROBE_TIMEOUT_S} s")
    lines = done.stdout.strip().splitlines()
    if done.returncode == 0 and lines:
        try:
            return Probe(**json.loads(lines[-1]))
        except (ValueError, TypeError):
            pass
    if done.returncode < 0:
        return Probe(False, error=f"the OpenCL runtime crashed (signal {-done.returncode})")
    last = (done.stderr.strip().splitlines() or ["no output"])[-1]
    return Probe(False, error=f"exit code {done.returncode}: {last}")


def fastest_working(devices: Sequence[DeviceInfo]) -> Optional[DeviceInfo]:
    """The device whose probe frame is fastest among those whose kernels build and run; None if none does."""
    working = [(result.frame_ms, info.index, info) for info in devices
               for result in [probe(info)] if result.works and result.frame_ms is not None]
    return min(working)[2] if working else None


def _measure(index: int, label: str) -> Probe:
    """In the child: the probe frame on device `index`, which must still be the one named `label`."""
    import numpy as np

    from clshade.default_scene import default_scene
    from clshade.device import list_devices
    from clshade.pipeline import Renderer

    devices = list_devices()
    if index >= len(devices) or devices[index].label != label:
        return Probe(False, error=f"device [{index}] is no longer {label!r}")
    try:
        start = time.perf_counter()
        renderer = Renderer(default_scene(*PROBE_SIZE), device=devices[index], method="phong")
        first = renderer.render()
        first_frame_s = time.perf_counter() - start
        times = []
        for _ in range(PROBE_FRAMES):
            start = time.perf_counter()
            renderer.render()
            times.append((time.perf_counter() - start) * 1e3)
    except Exception as error:   # whatever the runtime raises is the probe's answer, as one line
        return Probe(False, error=" ".join(f"{type(error).__name__}: {error}".split())[:300])
    if not np.isfinite(first).all() or first.max() <= first.min():
        return Probe(False, error="the frame came out blank or not finite")
    return Probe(True, first_frame_s=round(first_frame_s, 3), frame_ms=round(statistics.median(times), 3))


if __name__ == "__main__":
    print(json.dumps(asdict(_measure(int(sys.argv[1]), sys.argv[2]))))
