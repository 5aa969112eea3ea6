"""Frame timing as every benchmark reports it: the median of several frames after a warm-up, the Renderer
reused and the readback of the 8-bit image included."""
from __future__ import annotations

import os
import platform
import statistics
import time
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from clshade.renderer import Renderer


WARM_UP_S = 0.5
TURN_FRAMES = 3   # timed frames of a turn in interleaved rounds (settled_turn_ms)


def warm_up(draw: Callable[[], object], seconds: float = WARM_UP_S) -> None:
    """Untimed frames, at least one (it builds the kernels) and for at least `seconds`: after a single warm-up
    frame a process's first timed frames are still slower than the rest, while the runtime's threads and the
    caches settle (docs/performance.md, "How frames are timed"). The OpenGL peer warms up the same way."""
    start = time.perf_counter()
    draw()
    while time.perf_counter() - start < seconds:
        draw()


def frame_times_ms(renderer: Renderer, frames: int = 10, warm_up_s: float = WARM_UP_S,
                   **options: object) -> list[float]:
    """Wall times in ms of `frames` frames drawn with `options`, after warm_up(..., warm_up_s): 0 for one
    frame where the process has warmed up already."""
    def draw() -> None:
        renderer.render(dtype=np.uint8, **options)

    warm_up(draw, warm_up_s)
    return [timed_ms(draw) for _ in range(frames)]


def timed_ms(draw: Callable[[], object]) -> float:
    """Wall time in ms of one draw()."""
    start = time.perf_counter()
    draw()
    return (time.perf_counter() - start) * 1e3


def settled_turn_ms(draw: Callable[[], object], frames: int = TURN_FRAMES) -> float:
    """One turn of a variant in rounds of several: an untimed frame, then the median ms of `frames` frames. A cheap
    frame drawn right after other variants' frames takes longer than one drawn after its own, by an amount that
    depends on which variants those were: timed alone, its ratio to the baseline would depend on the round's
    company (docs/tradeoff.md, "How it is measured")."""
    draw()
    return statistics.median(timed_ms(draw) for _ in range(frames))


def median_frame_ms(renderer: Renderer, frames: int = 10, warm_up_s: float = WARM_UP_S, **options: object) -> float:
    return statistics.median(frame_times_ms(renderer, frames, warm_up_s, **options))


def paired_ratio(times: Sequence[float], base: Sequence[float], resamples: int = 2000) -> tuple[float, float, float]:
    """The median of the per-round ratios times / base (frames of the same rounds), and its 95 % bootstrap
    interval (a fixed seed: the same times give the same interval)."""
    ratios = np.asarray(times) / np.asarray(base)
    resampled = np.random.default_rng(0).choice(ratios, (resamples, len(ratios)))
    low, high = np.quantile(np.median(resampled, axis=1), [0.025, 0.975])
    return float(np.median(ratios)), float(low), float(high)


def machine_description(device_label: str) -> str:
    """What every benchmark prints of the machine it ran on: cores, CPU model, OpenCL device."""
    cpuinfo = Path("/proc/cpuinfo")
    lines = cpuinfo.read_text().splitlines() if cpuinfo.exists() else []
    cpu = next((line.split(":", 1)[1].strip() for line in lines if line.startswith("model name")),
               platform.machine())
    return f"{os.cpu_count()} cores, {cpu}; OpenCL device: {device_label}"
