"""The one-call entry point."""
from __future__ import annotations

from pathlib import Path
from typing import Optional, Union

import numpy as np

from clshade.pipeline import Renderer
from clshade.scene import Scene
from clshade.scenefile import load_scene


def render(scene_or_path: Union[Scene, str, Path], *, method: Optional[str] = None, model: Optional[str] = None,
           size: Optional[tuple[int, int]] = None, dtype: type = np.float32, device: Optional[str] = None,
           cull: Optional[str] = None, precision: Optional[str] = None, math: Optional[str] = None,
           renormalize: Optional[bool] = None, kernels: Optional[str] = None) -> np.ndarray:
    """Renders a scene (or a scene file) once.

    Returns (height, width, 3): float32 linear RGB in [0, 1], or with dtype=numpy.uint8 the PNG's 8-bit values.
    size=(width, height) replaces the output size (fov_y stays, the aspect follows). The other keywords
    override the scene's `[shading]` table; None keeps the scene's value. device: see clshade.device.
    """
    scene = scene_or_path if isinstance(scene_or_path, Scene) else load_scene(scene_or_path)
    scene = scene.with_options(size=size, method=method, model=model, cull=cull, precision=precision, math=math,
                               renormalize=renormalize, kernels=kernels)
    return Renderer(scene, device=device).render(dtype=dtype)
