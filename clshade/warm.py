"""Kernels built ahead of time (`clshade warm`): a CI image, or a job's first step, draws one frame of each variant
a later process will ask for, then keeps the programs' binaries in clshade's cache (clshade.binaries), so that
a later process's first frame builds nothing, even where the runtimes' own caches are empty. docs/performance.md,
"Cold start", says how a CI job keeps the cache.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence, Union

import numpy as np

from clshade.device import ComputeDevice, DeviceInfo
from clshade.renderer import Renderer
from clshade.scene import METHODS, MODELS, Scene

DTYPES = (np.float32, np.uint8)   # the library's default image, and the PNG's values


@dataclass(frozen=True)
class Warmed:
    scene: str
    device: str
    method: str
    model: str
    dtype: str
    seconds: float   # the variant's first frame: its builds, where there were any, and the frame

    def __str__(self) -> str:
        return f"{self.scene}: {self.method}/{self.model} {self.dtype} on {self.device}: {self.seconds:.2f} s"


def warm(scenes: Sequence[Union[Scene, str, Path]], devices: Sequence[DeviceInfo], *,
         methods: Sequence[str] = METHODS, models: Sequence[str] = MODELS) -> Iterator[Warmed]:
    """Draws one frame of every method x model x image type of each scene on each device, each scene's other
    shading options as its file gives them, and yields each one's time as it is done; after each scene's frames
    on a device, keeps the binaries of the programs they built (a scene's variants are fewer than the programs
    the process holds per device, PROGRAM_CACHE_SIZE)."""
    for info in devices:
        device = ComputeDevice(info)
        for scene in scenes:
            renderer = Renderer(scene, device=device)
            for method in methods:
                for model in models:
                    for dtype in DTYPES:
                        start = time.perf_counter()
                        renderer.render(method=method, model=model, dtype=dtype)
                        yield Warmed(renderer.scene.name, info.label, method, model, np.dtype(dtype).name,
                                     time.perf_counter() - start)
            device.keep_binaries()
