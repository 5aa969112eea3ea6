"""What a variant's kernel builds cost: a first process with PoCL's disk cache cold, a second process with it
warm, and in one process a second Renderer with its own context (PoCL's disk cache) or sharing the first's
ComputeDevice (clshade's in-memory cache: no build at all).

    python bench/build_cache.py [--size 640x480] [--device N]

pyopencl's own binary cache is bypassed on PoCL, so PoCL's cache (POCL_CACHE_DIR, default ~/.cache/pocl) is
the one that matters; this script points it at a fresh temporary folder for the cold run.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

from clshade.timing import machine_description

CHILD = r"""
import json, sys, time
import numpy as np
import clshade
from clshade.device import ComputeDevice
from clshade.device_choice import choose_device
size = tuple(int(v) for v in sys.argv[1].split("x"))
scene = clshade.default_scene(*size)
start = time.perf_counter()
first = clshade.Renderer(scene, device=sys.argv[2] or None)
first.render(dtype=np.uint8)
first_ms = (time.perf_counter() - start) * 1e3
start = time.perf_counter()
own = clshade.Renderer(scene, device=first.device.info)
own.render(dtype=np.uint8)
own_ms = (time.perf_counter() - start) * 1e3
start = time.perf_counter()
shared = clshade.Renderer(scene, device=first.device)
shared.render(dtype=np.uint8)
shared_ms = (time.perf_counter() - start) * 1e3
print(json.dumps({"first": first_ms, "own_context": own_ms, "shared_device": shared_ms,
                  "device": first.device.info.label}))
"""


def run_child(size: str, device: str, cache: str) -> dict:
    env = {**os.environ, "POCL_CACHE_DIR": cache}
    done = subprocess.run([sys.executable, "-c", CHILD, size, device], env=env, capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--device", default="")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as cache:
        cold = run_child(args.size, args.device, cache)
        warm = run_child(args.size, args.device, cache)
    print(f"machine: {machine_description(cold['device'])}; default scene at {args.size}, Phong shading")
    print("Renderer(scene) to the first 8-bit image, ms:")
    print(f"{'':34}{'first process':>15}{'second process':>16}")
    print(f"{'first Renderer (PoCL cache)':34}{cold['first']:>15.0f}{warm['first']:>16.0f}"
          f"   <- cold, then warm disk cache")
    print(f"{'second Renderer, own context':34}{cold['own_context']:>15.0f}{warm['own_context']:>16.0f}")
    print(f"{'second Renderer, shared device':34}{cold['shared_device']:>15.0f}{warm['shared_device']:>16.0f}"
          f"   <- in-memory kernels")


if __name__ == "__main__":
    main()
