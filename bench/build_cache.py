"""What a variant's kernel builds cost: a first process with PoCL's disk cache cold, a second process with it
warm, and in one process a second Renderer (the process's programs for the device, clshade's in-memory cache:
no build at all). bench/cold_start.py measures a scanned mesh's first frames, split into builds and launches.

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
size = tuple(int(v) for v in sys.argv[1].split("x"))
scene = clshade.default_scene(*size)
start = time.perf_counter()
first = clshade.Renderer(scene, device=sys.argv[2] or None)
first.render(dtype=np.uint8)
first_ms = (time.perf_counter() - start) * 1e3
start = time.perf_counter()
second = clshade.Renderer(scene, device=first.device.info)
second.render(dtype=np.uint8)
second_ms = (time.perf_counter() - start) * 1e3
print(json.dumps({"first": first_ms, "second": second_ms, "device": first.device.info.label}))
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
    print(f"{'second Renderer in the process':34}{cold['second']:>15.0f}{warm['second']:>16.0f}"
          f"   <- in-memory programs")


if __name__ == "__main__":
    main()
