"""Time per frame: median of N frames with the Renderer reused (readback of the 8-bit image included), at
several sizes, and the first frame (Renderer(scene) to the first image, kernel builds included).

    python bench/frame_time.py [SCENE] [--sizes 640x480,1920x1080] [--frames 10] [--device N]

Without SCENE it draws examples/scene.toml. PoCL caches compiled kernels on disk, so a first frame is "cold"
only in a process whose variant PoCL has never built: run it twice to see both.
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

import clshade
from clshade.scenefile import parse_size
from clshade.timing import frame_times_ms, machine_description

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "scene.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", type=Path, default=EXAMPLE)
    parser.add_argument("--sizes", default="640x480,1920x1080")
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--device")
    parser.add_argument("--methods", default="flat,gouraud,phong")
    args = parser.parse_args()

    scene = clshade.load_scene(args.scene)
    print(f"scene {args.scene} ({sum(len(m.faces) for m in scene.meshes)} triangles, {len(scene.lights)} lights)")

    print(f"{'size':>10} {'method':>8} {'first frame ms':>15} {'median ms':>10} {'min ms':>8}")
    for size in (parse_size(text) for text in args.sizes.split(",")):
        for method in args.methods.split(","):
            start = time.perf_counter()
            renderer = clshade.Renderer(scene.with_options(size=size, method=method), device=args.device)
            renderer.render(dtype=np.uint8)
            first = time.perf_counter() - start
            times = frame_times_ms(renderer, args.frames)
            print(f"{size[0]:>5}x{size[1]:<4} {method:>8} {first * 1e3:>15.1f} "
                  f"{statistics.median(times):>10.1f} {min(times):>8.1f}")
    print(f"machine: {machine_description(renderer.device.info.label)}")


if __name__ == "__main__":
    main()
