"""--min-ssim run after run: which variant it picks for a few targets, whether the same command picks the same one
every time, what a choice costs, and what the same call costs once its measurements are cached.

    python bench/choose.py [SCENE.toml ...] [--targets 0.95,0.99,0.995,0.999] [--runs 5] [--size 1920x1080]
                           [--device N] [--out FILE.md]

Without SCENE: bench/tradeoff.py's built-in scenes. Each run is a process of its own that decides afresh
(`choose_variant(..., cache=False)`, PoCL's kernel cache warm after the first), as the same command run again
would. Then one call keeps its measurements and one more decides from them. Where bench/tradeoff.py has kept the
scene's ideal image at this size (its cache), the pick's SSIM on the whole frame is given beside the estimate.
Prints (and with --out writes) a Markdown table.
"""
from __future__ import annotations

import argparse
import collections
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

import clshade
import clshade.choose
from clshade.caches import cache_home, scene_digest
from clshade.choose import choose_variant
from clshade.device_choice import choose_device
from clshade.scenefile import parse_size
from clshade.timing import machine_description
from tradeoff import DEFAULT_SCENES, IDEAL_DIR, load_case

HERE = Path(__file__).resolve().parent


def scene_at(name: str, size: tuple[int, int]) -> clshade.Scene:
    return load_case(name).scene.with_options(size=size)


def child(name: str, size: tuple[int, int], targets: Sequence[float], device: Optional[str]) -> None:
    """One run: every target decided afresh, printed as JSON lines."""
    scene = scene_at(name, size)
    for target in targets:
        choice = choose_variant(scene, target, device=device, cache=False)
        nxt = choice.runner_up
        print(json.dumps({"target": target, "pick": choice.chosen.label, "ms": choice.chosen.ms,
                          "ssim": choice.chosen.accuracy.ssim, "error": choice.chosen.accuracy.error,
                          "next": nxt.label if nxt else None, "next_ms": nxt.ms if nxt else None,
                          "met": choice.met, "cost": choice.costs["total"], "options": choice.chosen.options,
                          "device": choose_device(device).label}), flush=True)


def runs(name: str, size: tuple[int, int], targets: Sequence[float], device: Optional[str], count: int) -> list:
    out = []
    for _ in range(count):
        command = [sys.executable, str(Path(__file__).resolve()), "--child", name, "--size", f"{size[0]}x{size[1]}",
                   "--targets", ",".join(map(str, targets))] + (["--device", device] if device else [])
        done = subprocess.run(command, capture_output=True, text=True, check=True, cwd=HERE)
        out.append([json.loads(line) for line in done.stdout.splitlines() if line.startswith("{")])
    return out


def whole_frame_ssim(scene: clshade.Scene, options: dict, device: Optional[str]) -> Optional[float]:
    """The pick's SSIM against the whole frame's ideal image, where bench/tradeoff.py has kept it."""
    kept = sorted((cache_home() / IDEAL_DIR).glob(f"ideal-{scene_digest(scene)}-*.npy"))
    if not kept:
        return None
    image = clshade.Renderer(scene.with_options(**options), device=device).render()
    return clshade.compare(image, np.load(kept[-1])).ssim


def cached_cost(scene: clshade.Scene, target: float, device: Optional[str]) -> tuple[float, float]:
    """(s, s): a call that keeps its measurements, then the same call decided from them, in a cache file of its
    own (in clshade's cache folder, as PoCL's kernel cache stays where it is)."""
    kept_in = clshade.choose.CHOICES_FILE
    clshade.choose.CHOICES_FILE = f"bench-choices-{os.getpid()}.json"
    try:
        first = choose_variant(scene, target, device=device).costs["total"]
        start = time.perf_counter()
        assert choose_variant(scene, target, device=device).cached
        return first, time.perf_counter() - start
    finally:
        (cache_home() / clshade.choose.CHOICES_FILE).unlink(missing_ok=True)
        clshade.choose.CHOICES_FILE = kept_in


def main(argv: Optional[Sequence[str]] = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", metavar="SCENE")
    parser.add_argument("--targets", default="0.95,0.99,0.995,0.999")
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--device")
    parser.add_argument("--out", type=Path)
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    size, targets = parse_size(args.size), [float(t) for t in args.targets.split(",")]
    if args.child:
        return child(args.child, size, targets, args.device)
    lines = ["| scene | S | picks in the runs | agree | lead over the next | SSIM estimate | whole frame | "
             "cost s (median, max) | kept / cached call s |", "| --- |" + " ---: |" * 2 + " --- |" + " ---: |" * 5]
    device_label = ""
    for name in args.scenes or list(DEFAULT_SCENES):
        scene = scene_at(name, size)
        results = runs(name, size, targets, args.device, args.runs)
        for k, target in enumerate(targets):
            picks = [run[k] for run in results]
            device_label = picks[0]["device"]
            counts = collections.Counter(p["pick"] for p in picks)
            top = max(picks, key=lambda p: counts[p["pick"]])
            leads = [p["next_ms"] / p["ms"] for p in picks if p["next_ms"]]
            whole = whole_frame_ssim(scene, top["options"], args.device)
            first, again = cached_cost(scene, target, args.device)
            costs = [p["cost"] for p in picks]
            lines.append(
                f"| {Path(name).stem} | {target} | {', '.join(f'{n} x{c}' for n, c in counts.most_common())}"
                f"{'' if top['met'] else ' (none met S)'} | {counts[top['pick']]} of {len(picks)} | "
                f"{f'{statistics.median(leads):.2f}x' if leads else 'alone'} | "
                f"{top['ssim']:.5f} +- {top['error']:.5f} | {'' if whole is None else f'{whole:.5f}'} | "
                f"{statistics.median(costs):.2f}, {max(costs):.2f} | {first:.2f} / {again:.3f} |")
            print(lines[-1], flush=True)
    text = (f"Machine: {machine_description(device_label)}. {size[0]}x{size[1]}, {args.runs} runs a scene, each "
            f"a process deciding afresh.\n\n" + "\n".join(lines) + "\n")
    if args.out:
        args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
