"""The one-call entry point."""
from __future__ import annotations

import logging
from pathlib import Path
from typing import Optional, Sequence, Union

import numpy as np

from clshade.errors import UsageError
from clshade.outputs import Frame, validate_outputs
from clshade.renderer import Renderer
from clshade.scene import Scene
from clshade.scenefile import load_scene

log = logging.getLogger("clshade")


def render(scene_or_path: Union[Scene, str, Path], *, method: Optional[str] = None, model: Optional[str] = None,
           size: Optional[tuple[int, int]] = None, dtype: type = np.float32, device: Optional[str] = None,
           cull: Optional[str] = None, precision: Optional[str] = None, math: Optional[str] = None,
           renormalize: Optional[bool] = None, kernels: Optional[str] = None,
           samples: Optional[int] = None, sample_shading: Optional[str] = None,
           min_ssim: Optional[float] = None, choice_cache: bool = True,
           outputs: Union[None, str, Sequence[str]] = None) -> Union[np.ndarray, Frame]:
    """Renders a scene (or a scene file) once.

    Returns (height, width, 3): float32 linear RGB in [0, 1], or with dtype=numpy.uint8 the PNG's 8-bit values;
    with outputs (names of per-pixel outputs: docs/outputs.md), a clshade.Frame of exactly those instead.
    size=(width, height) replaces the output size (fov_y stays, the aspect follows), samples (1, 4 or 16) its
    `[output] samples` (anti-aliasing). The other keywords override the scene's `[shading]` table; None keeps
    the scene's value. device: see clshade.device.
    min_ssim=S instead picks method, precision, math, renormalize, kernels, samples and sample_shading: the fastest
    variant whose SSIM against the ideal image meets S on this scene, its frames of `dtype` (clshade.choose; the
    choice and its cost are logged to the "clshade" logger at INFO level). What it measures is kept per scene, size,
    dtype and device; choice_cache=False measures afresh and keeps nothing.
    """
    if outputs is not None:
        outputs = validate_outputs(outputs)   # before anything is built
    scene = scene_or_path if isinstance(scene_or_path, Scene) else load_scene(scene_or_path)
    scene = scene.with_options(size=size, method=method, model=model, cull=cull, precision=precision, math=math,
                               renormalize=renormalize, kernels=kernels, samples=samples,
                               sample_shading=sample_shading)
    if min_ssim is not None:
        given = [name for name, value in dict(method=method, precision=precision, math=math,
                                              renormalize=renormalize, kernels=kernels, samples=samples,
                                              sample_shading=sample_shading).items() if value is not None]
        if given:
            raise UsageError(f"min_ssim chooses {', '.join(given)} itself: give one or the other")
        from clshade.choose import choose_variant
        from clshade.device import ComputeDevice
        from clshade.device_choice import choose_device
        # the probe's device is the frame's: the chosen variant is built already
        device = ComputeDevice(choose_device(device))
        choice = choose_variant(scene, min_ssim, device=device, dtype=dtype, cache=choice_cache)
        log.info(choice.describe())
        scene = scene.with_options(**choice.chosen.options)
    return Renderer(scene, device=device).render(dtype=dtype, outputs=outputs)
