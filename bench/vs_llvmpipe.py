"""clshade against OpenGL on Mesa's llvmpipe: the same scene files, the same frames, in one run.

    pip install -e .[bench]        # moderngl; EGL and llvmpipe come from Mesa (Debian: libegl1 libegl-mesa0
                                   # libgl1-mesa-dri)
    python bench/vs_llvmpipe.py [SCENE...] [--size 1920x1080] [--frames 10] [--rounds 3]
                                [--device N [--device M...] | --device all] [--stages] [--out FILE.md]

For each scene, both renderers warmed up, --frames frames each per round, readback into host memory included for
both (clshade's dtype=numpy.uint8 image against the peer's RGBA8 read), the default (accurate) variant, for flat,
Gouraud and Phong shading. The peer runs in its own process (see gl_peer.py), so the two never share the cores;
they take turns, --rounds rounds of the peer's frames then each device's clshade frames, so that a slow spell of a
shared machine falls on all of them rather than on one. For every cell (scene, device, method) it prints the
medians over all rounds' frames, their ratio, the range of the rounds' own ratios, and the SSIM between the two
images, so that the speed is compared on the same picture; then, per device, each method's time over Phong's.
Without SCENE it draws the built-in scene. --device all: every device but a simulator; the default: clshade's
default device. --stages adds each stage's device time (OpenCL profiling events, median of the frames) per cell.
bench/scan_scenes.py writes scene files for the scanned meshes.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

import clshade
from clshade.device import ComputeDevice, list_devices
from clshade.device_choice import choose_device
from clshade.scenefile import parse_size
from clshade.timing import frame_times_ms, machine_description, warm_up
from gl_peer import PeerUnavailable   # the class only: the peer itself runs in a process of its own

PEER = Path(__file__).resolve().parent / "gl_peer.py"


def run_peer(scene_arg: str, size: str, methods: str, frames: int, out: Path) -> dict:
    done = subprocess.run([sys.executable, str(PEER), scene_arg, "--size", size, "--methods", methods,
                           "--frames", str(frames), "--out", str(out)], capture_output=True, text=True)
    if done.returncode != 0:
        return {"unavailable": f"the peer process failed: {done.stderr.strip().splitlines()[-1:]}"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def compare_with_peer(scene_path: Optional[Path], size: Optional[str] = None, frames: int = 10,
                      device: Optional[str] = None, methods: str = "flat,gouraud,phong", rounds: int = 3) -> dict:
    """compare_devices() for one device."""
    return compare_devices(scene_path, size, frames, [device], methods, rounds)[0]


def compare_devices(scene_path: Optional[Path], size: Optional[str] = None, frames: int = 10,
                    devices: Sequence[Optional[str]] = (None,), methods: str = "flat,gouraud,phong",
                    rounds: int = 3, stages: bool = False) -> list[dict]:
    """The renderers on one scene, taking turns: `rounds` rounds of the peer's frames then each device's, each
    renderer warmed up in each, so that a slow spell of this shared machine falls on all. Per device {"scene",
    "triangles", "size", "machine", "device", "peer", "rows": [{"method", "clshade_ms", "llvmpipe_ms", "ratio",
    "round_ratios", "ssim", "stages"}]}, times the medians over all rounds' frames ("stages": device ms per stage,
    with stages=True); raises PeerUnavailable with the reason where EGL or llvmpipe is missing."""
    scene = clshade.load_scene(scene_path) if scene_path else clshade.default_scene()
    if size:
        scene = scene.with_options(size=parse_size(size))
    out = scene.output
    size = f"{out.width}x{out.height}"
    method_list = methods.split(",")
    renderers = [clshade.Renderer(scene, device=device) for device in devices]
    ours = [{method: [] for method in method_list} for _ in renderers]
    round_ratios = [{method: [] for method in method_list} for _ in renderers]
    theirs = {method: [] for method in method_list}
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(rounds):
            peer = run_peer(str(scene_path.resolve()) if scene_path else "builtin", size, methods, frames,
                            Path(folder))
            if "unavailable" in peer:
                raise PeerUnavailable(peer["unavailable"])
            for method in method_list:
                theirs[method] += peer["times"][method]
            for renderer, times, ratios in zip(renderers, ours, round_ratios):
                for method in method_list:
                    our_times = frame_times_ms(renderer, frames, method=method)
                    ratios[method].append(statistics.median(our_times) / statistics.median(peer["times"][method]))
                    times[method] += our_times
        peer_images = {method: np.load(Path(folder) / f"{method}.npy") for method in method_list}
    results = []
    for renderer, times, ratios in zip(renderers, ours, round_ratios):
        profiled = clshade.Renderer(scene, device=ComputeDevice(renderer.device.info, profile=True)) if stages else None
        rows = []
        for method in method_list:
            ours_ms, theirs_ms = statistics.median(times[method]), statistics.median(theirs[method])
            ssim = clshade.compare(renderer.render(method=method, dtype=np.uint8), peer_images[method]).ssim
            rows.append({"method": method, "clshade_ms": ours_ms, "llvmpipe_ms": theirs_ms,
                         "ratio": ours_ms / theirs_ms, "round_ratios": ratios[method], "ssim": ssim,
                         "stages": stage_times(profiled, method, frames) if profiled else {}})
        results.append({"scene": str(scene_path or "built-in"), "triangles": sum(len(m.faces) for m in scene.meshes),
                        "lights": len(scene.lights), "size": size,
                        "machine": machine_description(renderer.device.info.label),
                        "device": renderer.device.info.label, "peer": peer["renderer"], "rounds": rounds,
                        "rows": rows})
    return results


def stage_times(renderer: clshade.Renderer, method: str, frames: int) -> dict[str, float]:
    """Each stage's device time in ms, the median over `frames` frames after a warm-up, on a profiling queue."""
    warm_up(lambda: renderer.render(dtype=np.uint8, method=method))
    samples: dict[str, list[float]] = {}
    for _ in range(frames):
        renderer.render(dtype=np.uint8, method=method)
        for stage, ms in renderer.stage_times_ms().items():
            samples.setdefault(stage, []).append(ms)
    return {stage: statistics.median(values) for stage, values in samples.items()}


def device_arguments(requested: list[str]) -> list[Optional[str]]:
    """--device values as Renderer(device=...) takes them: none given, the default device; "all", every device
    that is not a simulator, the default first."""
    if not requested:
        return [None]
    if requested == ["all"]:
        default = choose_device().index
        found = [info.index for info in list_devices() if not info.is_simulator]
        return [str(index) for index in sorted(found, key=lambda index: index != default)]
    return requested


def table(results: list[dict]) -> list[str]:
    """Markdown: a row per (scene, method) of one device's results, then each method's time over Phong's."""
    stage_names = list(dict.fromkeys(stage for result in results for row in result["rows"] for stage in row["stages"]))
    lines = ["| scene | triangles | size | method | clshade ms | llvmpipe ms | ratio | per round | SSIM |"
             + "".join(f" {stage} |" for stage in stage_names),
             "| --- | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: |" + " ---: |" * len(stage_names)]
    for result in results:
        for row in result["rows"]:
            spread = f"{min(row['round_ratios']):.2f}-{max(row['round_ratios']):.2f}"
            lines.append(f"| {Path(result['scene']).stem} | {result['triangles']} | {result['size']} | {row['method']} "
                         f"| {row['clshade_ms']:.1f} | {row['llvmpipe_ms']:.1f} | {row['ratio']:.2f} | {spread} "
                         f"| {row['ssim']:.4f} |" + "".join(f" {row['stages'].get(stage, 0.0):.2f} |"
                                                          for stage in stage_names))
    lines += ["", "each method's time over Phong's (clshade, then llvmpipe):", "",
              "| scene | size | flat | Gouraud | llvmpipe flat | llvmpipe Gouraud |",
              "| --- | --- | ---: | ---: | ---: | ---: |"]
    for result in results:
        by = {row["method"]: row for row in result["rows"]}
        if not {"flat", "gouraud", "phong"} <= set(by):
            continue
        ours = [by[m]["clshade_ms"] / by["phong"]["clshade_ms"] for m in ("flat", "gouraud")]
        theirs = [by[m]["llvmpipe_ms"] / by["phong"]["llvmpipe_ms"] for m in ("flat", "gouraud")]
        lines.append(f"| {Path(result['scene']).stem} | {result['size']} | "
                     + " | ".join(f"{v:.2f}" for v in ours + theirs) + " |")
    return lines


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", type=Path)
    parser.add_argument("--size", help="replace the scenes' output size, e.g. 1920x1080")
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--device", action="append", default=[], help="an OpenCL device (repeatable), or all")
    parser.add_argument("--methods", default="flat,gouraud,phong")
    parser.add_argument("--rounds", type=int, default=3, help="turns each renderer takes (default 3)")
    parser.add_argument("--stages", action="store_true", help="also each stage's device time")
    parser.add_argument("--out", type=Path, help="also write the tables here (markdown)")
    args = parser.parse_args()
    if args.frames < 1 or args.rounds < 1:
        parser.error("--frames and --rounds must be at least 1")
    for path in args.scenes:
        if not path.is_file():
            parser.error(f"no scene file {path}")
    devices = device_arguments(args.device)
    by_device: dict[str, list[dict]] = {}
    for scene_path in args.scenes or [None]:
        try:
            results = compare_devices(scene_path, args.size, args.frames, devices, args.methods, args.rounds,
                                      args.stages)
        except PeerUnavailable as reason:
            print(f"vs_llvmpipe: the OpenGL peer is unavailable: {reason}", file=sys.stderr)
            return 2
        for result in results:
            by_device.setdefault(result["device"], []).append(result)
            print(f"{Path(result['scene']).stem}, {result['size']}, {result['device']}: " +
                  ", ".join(f"{row['method']} {row['clshade_ms']:.1f} / {row['llvmpipe_ms']:.1f} ms = "
                            f"{row['ratio']:.2f}" for row in result["rows"]), flush=True)
    first = next(iter(by_device.values()))[0]
    lines = [f"machine: {first['machine'].split('; OpenCL device')[0]}", f"peer: {first['peer']}",
             f"times: medians of {args.rounds} rounds x {args.frames} frames, the renderers taking turns; per round: "
             f"the range of the rounds' own ratios", ""]
    for device, results in by_device.items():
        lines += [f"### {device}", "", *table(results), ""]
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
