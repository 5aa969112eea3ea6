"""Kernels built ahead of time (clshade.warm, `clshade warm`): every variant's programs built and their binaries kept
(clshade.binaries), so that a fresh process draws without a build."""
import os
import subprocess
import sys

import numpy as np

from clshade import binaries
from clshade.device import ComputeDevice
from clshade.device_choice import choose_device
from clshade.renderer import Renderer
from clshade.scene import METHODS, MODELS
from clshade.stages import stages_of
from clshade.warm import DTYPES, warm
from tests.scenes import torus_scene

# what warm builds for a scene: one geometry program; raster programs per method, model (but flat's, lit before
# rasterization) and image type; light programs per model
PROGRAMS = 1 + (2 + 4 + 4) + 2


def test_warm_builds_the_programs_of_every_method_model_and_image_type(device, monkeypatch, tmp_path):
    monkeypatch.setenv(binaries.CACHE_ENV, str(tmp_path))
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
    assert len(needed) == PROGRAMS
    assert asked == needed


# In a process with every cache empty but the one `clshade warm` filled: each method and model's frame, the number
# of programs built from source, and a hash of the images.
DRAW = """
import hashlib, numpy as np, clshade
renderer = clshade.Renderer(clshade.default_scene(16, 16))
images = [renderer.render(method=m, model=n, dtype=d) for m in ("flat", "gouraud", "phong")
          for n in ("phong", "blinn-phong") for d in (np.float32, np.uint8)]
print(renderer.device.builds, hashlib.sha256(b"".join(i.tobytes() for i in images)).hexdigest())
"""


def test_clshade_warm_keeps_binaries_a_fresh_process_draws_with_and_builds_nothing(tmp_path):
    # as a CI job would run it: every cache empty, the built-in scene, the default device
    # the device named: with XDG_CACHE_HOME empty, choosing the default would probe every device first
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "xdg"), binaries.CACHE_ENV: str(tmp_path / "programs"),
           "CLSHADE_DEVICE": str(choose_device().index)}
    done = subprocess.run([sys.executable, "-m", "clshade", "warm", "--size", "16x16"],
                          env={**env, "POCL_CACHE_DIR": str(tmp_path / "pocl-warm")}, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 13 and lines[-1].startswith("warm: 12 variants of 1 scene(s) on 1 device(s)"), lines
    assert len(list((tmp_path / "programs").glob("*.bin"))) == PROGRAMS

    def draw(**more: str) -> list[str]:
        done = subprocess.run([sys.executable, "-c", DRAW], env={**env, **more}, capture_output=True, text=True,
                              timeout=600)
        assert done.returncode == 0, done.stderr
        return done.stdout.split()

    # a runner that kept clshade's cache only: PoCL's is empty, and nothing is built
    builds, image = draw(POCL_CACHE_DIR=str(tmp_path / "pocl-empty"))
    assert builds == "0"
    # without the binaries, everything is built, and the images are the same bits
    builds, same = draw(POCL_CACHE_DIR=str(tmp_path / "pocl-other"), **{binaries.CACHE_ENV: ""})
    assert int(builds) == PROGRAMS and same == image


def test_warm_refuses_a_bad_scene_or_device_in_one_line(cli_error, tmp_path):
    assert "missing.toml" in cli_error("warm", tmp_path / "missing.toml")
    assert "device 99" in cli_error("warm", "--device", "99")
