"""Kernels built ahead of time (clshade.warm, `clshade warm`): every variant's programs, into the runtimes' caches."""
import os
import subprocess
import sys

import numpy as np

from clshade.device import ComputeDevice
from clshade.renderer import Renderer
from clshade.scene import METHODS, MODELS
from clshade.stages import stages_of
from clshade.warm import DTYPES, warm
from tests.scenes import torus_scene


def test_warm_builds_the_programs_of_every_method_model_and_image_type(device, monkeypatch):
    scene = torus_scene(24)
    asked = set()
    program = ComputeDevice.program

    def recorded(self, file_name, options):
        asked.add((file_name, tuple(options)))
        return program(self, file_name, options)

    monkeypatch.setattr(ComputeDevice, "program", recorded)
    warmed = list(warm([scene], [device]))
    assert [(w.method, w.model, w.dtype) for w in warmed] == [
        (method, model, np.dtype(dtype).name) for method in METHODS for model in MODELS for dtype in DTYPES]
    renderer = Renderer(scene, device=device)
    variants = [renderer.variant(method=method, model=model, dtype=dtype)
                for method in METHODS for model in MODELS for dtype in DTYPES]
    needed = {(stage.source, tuple(stage.options(variant, ("color",)))) for variant in variants
              for stage in stages_of(variant)}
    # one geometry program; raster programs per method, model (but flat's, lit before rasterization) and image
    # type; light programs per model
    assert len(needed) == 1 + (2 + 4 + 4) + 2
    assert asked == needed


def test_clshade_warm_fills_an_empty_kernel_cache(tmp_path):
    # as a CI image would run it: empty caches, the built-in scene, the default device
    env = {**os.environ, "POCL_CACHE_DIR": str(tmp_path / "pocl"), "XDG_CACHE_HOME": str(tmp_path / "xdg")}
    done = subprocess.run([sys.executable, "-m", "clshade", "warm", "--size", "16x16"], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 13 and lines[-1].startswith("warm: 12 variants of 1 scene(s) on 1 device(s)"), lines
    cached = [path for path in tmp_path.rglob("*") if path.is_file()]
    assert cached, "no kernel binary was cached"


def test_warm_refuses_a_bad_scene_or_device_in_one_line(cli_error, tmp_path):
    assert "missing.toml" in cli_error("warm", tmp_path / "missing.toml")
    assert "device 99" in cli_error("warm", "--device", "99")
