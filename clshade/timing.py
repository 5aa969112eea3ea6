"""Frame timing as every benchmark reports it: the median of several frames after a warm-up, the Renderer
reused and the readback of the 8-bit image included."""
from __future__ import annotations

import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from clshade.pipeline import Renderer


def frame_times_ms(renderer: Renderer, frames: int = 10, **options: object) -> list[float]:
    """Wall times in ms of `frames` frames drawn with `options`, after one untimed warm-up frame."""
    renderer.render(dtype=np.uint8, **options)
    times = []
    for _ in range(frames):
        start = time.perf_counter()
        renderer.render(dtype=np.uint8, **options)
        times.append((time.perf_counter() - start) * 1e3)
    return times


def median_frame_ms(renderer: Renderer, frames: int = 10, **options: object) -> float:
    return statistics.median(frame_times_ms(renderer, frames, **options))


def machine_description(device_label: str) -> str:
    """What every benchmark prints of the machine it ran on: cores, CPU model, OpenCL device."""
    cpuinfo = Path("/proc/cpuinfo")
    lines = cpuinfo.read_text().splitlines() if cpuinfo.exists() else []
    cpu = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")),
               platform.machine())
    return f"{os.cpu_count()} cores, {cpu}; OpenCL device: {device_label}"
