"""--min-ssim's estimate of a frame's SSIM against the ideal image, held to the whole frame's SSIM: every candidate
variant of each scene, its estimate and standard error (clshade.accuracy) beside compare() against the whole
frame's ideal image, and how far apart they are, in SSIM and in standard errors.

    python bench/probe_accuracy.py [SCENE ...] [--size 1920x1080] [--device N] [--dtype uint8|float32]

Without SCENE: bench/tradeoff.py's built-in scenes; a SCENE may be a scene file. The whole frame's ideal image is
the one bench/tradeoff.py keeps (computed where it has none: minutes at 1920x1080). Prints a Markdown table.
"""
from __future__ import annotations

import argparse
import time
from typing import Optional, Sequence

import numpy as np

from clshade.accuracy import AccuracyProbe
from clshade.choose import _defaults, candidates, label
from clshade.compare import compare
from clshade.reference import render_ideal
from clshade.renderer import Renderer
from clshade.scenefile import parse_size
from clshade.timing import machine_description
from tradeoff import DEFAULT_SCENES, kept, load_case


def rows_of(name: str, size: tuple[int, int], device: Optional[str], dtype: type) -> tuple[list[str], list, str, str]:
    """The scene's table rows, its (|estimate - whole|, |in errors|) pairs, a line on its probe, the device."""
    case = load_case(name)
    scene = case.scene.with_options(size=size)
    ideal = kept("ideal", scene, lambda: render_ideal(scene, method="phong", renormalize=True))
    renderer = Renderer(scene, device=device)
    start = time.perf_counter()
    probe = AccuracyProbe.of(renderer, _defaults())
    probe_s = time.perf_counter() - start
    lines, gaps = [], []
    for options in candidates(renderer.device.info.has_fp64):
        image = renderer.render(dtype=dtype, **options)
        estimate, whole = probe.estimate(image), compare(image, ideal).ssim
        gap = estimate.ssim - whole
        z = gap / estimate.error if estimate.error else (0.0 if gap == 0 else float("inf"))
        gaps.append((abs(gap), abs(z)))
        lines.append(f"| {case.name} | {label(options)} | {whole:.6f} | {estimate.ssim:.6f} | {estimate.error:.6f} | "
                     f"{gap:+.6f} | {z:+.1f} |")
    largest = max(gaps)
    lines.append(f"| {case.name} | largest | | | | {largest[0]:.6f} | {max(z for _, z in gaps):.1f} |")
    note = (f"{case.name}: probe {probe_s:.2f} s, {probe.pixels} pixels of ideal image, "
            f"{'exact (one window)' if probe.exhaustive else f'{len(probe.tiles)} tiles'}")
    return lines, gaps, note, renderer.device.info.label


def main(argv: Optional[Sequence[str]] = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", metavar="SCENE")
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--device")
    parser.add_argument("--dtype", choices=("uint8", "float32"), default="uint8")
    args = parser.parse_args(argv)
    size, dtype = parse_size(args.size), np.dtype(args.dtype).type
    lines = ["| scene | variant | SSIM, whole frame | estimate | error | estimate - whole | in errors |",
             "| --- | --- |" + " ---: |" * 5]
    notes, gaps = [], []
    for name in args.scenes or list(DEFAULT_SCENES):
        scene_lines, scene_gaps, note, device_label = rows_of(name, size, args.device, dtype)
        lines += scene_lines
        gaps += scene_gaps
        notes.append(note)
        print(note, flush=True)
    print(f"\nMachine: {machine_description(device_label)}. {size[0]}x{size[1]}, {args.dtype} frames.\n")
    print("\n".join(lines))
    print(f"\n{len(gaps)} estimates: |estimate - whole| at most {max(g for g, _ in gaps):.6f}, "
          f"median {float(np.median([g for g, _ in gaps])):.6f}; at most {max(z for _, z in gaps):.1f} errors, "
          f"{sum(z > 2 for _, z in gaps)} beyond 2, {sum(z > 3 for _, z in gaps)} beyond 3.")


if __name__ == "__main__":
    main()
