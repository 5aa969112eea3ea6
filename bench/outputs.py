"""What each per-pixel output costs: frames of one output (or a set) against the colour frame, interleaved.

    python bench/outputs.py [MESH] [--up-axis y|z] [--sizes 640x480,1920x1080] [--method phong] [--pairs 15]
                            [--device N] [--out FILE.md]

For each size, one Renderer (bench/devices.py's scene of MESH, default ../shared/meshes/ogre.obj; the built-in
scene where that is absent), warmed up, then --pairs rounds in which the colour frame (dtype=numpy.uint8, readback
included) and every set of outputs below each draw one frame, in an order that rotates from round to round so
that a slow spell of this shared machine falls on all of them. Reported per set: the median ms and the median of
the rounds' ratios to the colour frame of the same round (below 1: cheaper than the colour). The sets: each
output alone, the ids and depth a vision pipeline asks for most, every output but colour, and colour with
every output.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import clshade
from clshade.outputs import OUTPUTS
from clshade.scenefile import parse_size
from clshade.timing import machine_description, warm_up
from devices import make_scene

DEFAULT_MESH = Path(__file__).resolve().parent.parent.parent / "shared" / "meshes" / "ogre.obj"
SETS = [("color",), *((name,) for name in OUTPUTS[1:]), ("triangle_id", "depth"), OUTPUTS[1:], OUTPUTS]


def label(outputs: tuple[str, ...]) -> str:
    if outputs == OUTPUTS:
        return "color + every output"
    if outputs == OUTPUTS[1:]:
        return "every output but color"
    return " + ".join(outputs)


def measure(renderer: clshade.Renderer, method: str, pairs: int) -> list[tuple[str, float, float]]:
    def draw(outputs):
        return renderer.render(method=method, dtype=np.uint8, outputs=None if outputs == ("color",) else outputs)

    for outputs in SETS:
        warm_up(lambda: draw(outputs), 0.3)
    times = {outputs: [] for outputs in SETS}
    for round_index in range(pairs):
        shift = round_index % len(SETS)
        for outputs in SETS[shift:] + SETS[:shift]:
            start = time.perf_counter()
            draw(outputs)
            times[outputs].append((time.perf_counter() - start) * 1e3)
    color = times[("color",)]
    return [(label(outputs), statistics.median(times[outputs]),
             statistics.median(t / c for t, c in zip(times[outputs], color))) for outputs in SETS]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh", nargs="?", type=Path, default=DEFAULT_MESH)
    parser.add_argument("--up-axis", choices=("y", "z"), default="y")
    parser.add_argument("--sizes", default="640x480,1920x1080")
    parser.add_argument("--method", default="phong", choices=("flat", "gouraud", "phong"))
    parser.add_argument("--pairs", type=int, default=15)
    parser.add_argument("--device")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args()
    lines = []
    for size in args.sizes.split(","):
        if args.mesh.exists():
            scene, name = make_scene(str(args.mesh), size, args.up_axis), args.mesh.stem
        else:
            scene, name = clshade.default_scene(*parse_size(size)), f"built-in ({args.mesh} is absent)"
        renderer = clshade.Renderer(scene, device=args.device)
        if not lines:
            lines += [f"machine: {machine_description(renderer.device.info.label)}",
                      f"method {args.method}, {args.pairs} rounds, medians; ratio: to the colour frame of the same "
                      f"round", "", "| scene | size | outputs | ms | ratio to colour |",
                      "| --- | --- | --- | ---: | ---: |"]
        triangles = sum(len(mesh.faces) for mesh in scene.meshes)
        for what, ms, ratio in measure(renderer, args.method, args.pairs):
            lines.append(f"| {name} ({triangles // 1000}k triangles) | {size} | {what} | {ms:.2f} | {ratio:.2f} |")
            print(lines[-1], flush=True)
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
