"""Issue 5's targets against llvmpipe, in one run: the built-in scene at 640x480, a ~70k-triangle mesh filling
most of a 1920x1080 frame with three lights, the same mesh subdivided to ~1M triangles, and the first frame.
Each on the fastest OpenCL device (the default) and on PyPI's PoCL where both are present.

    python bench/targets.py [--frames 10] [--rounds 3] [--out docs/performance/targets.md]

The meshes are generated (a UV sphere, subdivided twice by trimesh), so the run needs no files.
"""
from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import trimesh

import clshade
from clshade.device_choice import choose_device
from clshade.procedural import uv_sphere
from clshade.timing import machine_description
from gl_peer import PeerUnavailable
from scaling import scene_file
from vs_llvmpipe import compare_with_peer, device_arguments


def target_scenes(folder: Path) -> list[tuple[str, Path]]:
    """(label, scene file): the ~70k-triangle sphere filling most of the frame, and it subdivided to ~1M."""
    sphere = trimesh.Trimesh(*uv_sphere(132, 264), process=False)
    fine = sphere.subdivide().subdivide()
    scenes = []
    for label, mesh in ((f"{len(sphere.faces) // 1000}k triangles", sphere),
                        (f"{len(fine.faces) / 1e6:.1f}M triangles (subdivided)", fine)):
        mesh_path = folder / f"sphere-{len(mesh.faces)}.ply"
        mesh.export(mesh_path)
        # closer than scaling.py's camera: the sphere fills most of the frame's height
        scenes.append((label, scene_file(folder, mesh_path, 1920, 1080, eye=(0.0, 0.3, 2.25))))
    return scenes


def first_frame_s(scene_path: Path, device: str) -> float:
    """Renderer(scene) with the scene loaded, to the first 8-bit image; PoCL's cache is warm from the runs
    before. The median of three, each with its own Renderer (and OpenCL context)."""
    scene = clshade.load_scene(scene_path)
    times = []
    for _ in range(3):
        start = time.perf_counter()
        clshade.Renderer(scene, device=device).render(dtype=np.uint8)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10, help="frames per renderer and round (default 10)")
    parser.add_argument("--rounds", type=int, default=3, help="turns each renderer takes (default 3)")
    parser.add_argument("--out", type=Path, help="also write the tables here (markdown)")
    args = parser.parse_args()
    if args.frames < 1 or args.rounds < 1:
        parser.error("--frames and --rounds must be at least 1")
    devices = [choose_device(index) for index in device_arguments(["all"])]
    lines = [f"machine: {machine_description(devices[0].label)}",
             f"times: medians of {args.rounds} rounds x {args.frames} frames, clshade and llvmpipe taking turns; "
             f"per round: the range of the rounds' own ratios", ""]
    with tempfile.TemporaryDirectory() as folder:
        runs = [("built-in, 640x480", None)] + target_scenes(Path(folder))
        for info in devices:
            lines += [f"### {info.label}", "",
                      "| scene | method | clshade ms | llvmpipe ms | ratio | per round | SSIM |",
                      "| --- | --- | ---: | ---: | ---: | ---: | ---: |"]
            for label, scene_path in runs:
                try:
                    result = compare_with_peer(scene_path, frames=args.frames, device=str(info.index),
                                               methods="flat,gouraud,phong", rounds=args.rounds)
                except PeerUnavailable as reason:
                    print(f"targets: the OpenGL peer is unavailable: {reason}", file=sys.stderr)
                    return 2
                for row in result["rows"]:
                    lines.append(f"| {label} | {row['method']} | {row['clshade_ms']:.1f} | {row['llvmpipe_ms']:.1f} "
                                 f"| {row['ratio']:.2f} | {min(row['round_ratios']):.2f}-"
                                 f"{max(row['round_ratios']):.2f} | {row['ssim']:.4f} |")
                print("\n".join(lines[-3:]), flush=True)
            first = first_frame_s(runs[1][1], str(info.index))
            lines += ["", f"first frame ({runs[1][0]}, Renderer(scene) to the first image, PoCL cache warm): "
                          f"{first:.2f} s", ""]
            print(lines[-2], flush=True)
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(f"# Issue 5's targets\n\n`python bench/targets.py --out {args.out}`\n\n{text}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
