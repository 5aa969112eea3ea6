"""Cold start: what a fresh machine or CI runner waits for before clshade draws, with every kernel cache empty.

    python bench/cold_start.py [--mesh ../shared/meshes/ogre.obj] [--size 1920x1080] [--device N] [--runs 3]
                               [--base REV]

Each measurement is a new process given an empty PoCL cache (POCL_CACHE_DIR) and an empty XDG_CACHE_HOME
(pyopencl's binary cache, which serves Intel's runtime, and clshade's own), as a fresh runner has them. In it:
`import clshade`; the scene loaded (not timed); Renderer(scene) to the first 8-bit Phong image; then the first
frame of each other method and model on the same Renderer (a switch); then the same first frame once more in a
second process that finds the caches the first one filled (warm). Build times are ComputeDevice.program's
(clBuildProgram); the rest of a first frame is, on PoCL, mostly the first launches, where PoCL compiles each
kernel's work-group function. --base REV measures that revision too, in the same run, the two taking turns.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

HERE = Path(__file__).resolve()
REPO = HERE.parent.parent
DEFAULT_MESH = REPO.parent / "shared" / "meshes" / "ogre.obj"
SWITCHES = (("gouraud", "phong"), ("flat", "phong"), ("phong", "blinn-phong"))
CHILD_TIMEOUT_S = 300


def child(source: str, size: str, device: str) -> None:
    """In the measured process: prints one JSON line of seconds."""
    start = time.perf_counter()
    import numpy as np

    import clshade
    from clshade.device import ComputeDevice
    import_s = time.perf_counter() - start
    sys.path.insert(0, str(HERE.parent))
    from devices import make_scene
    scene = make_scene(source, size, "y") if source else clshade.default_scene(*map(int, size.split("x")))
    build_s = [0.0]
    original = ComputeDevice.program

    def timed_program(self, file_name, options):
        before, begun = self.builds, time.perf_counter()
        program = original(self, file_name, options)
        if self.builds > before:
            build_s[0] += time.perf_counter() - begun
        return program

    ComputeDevice.program = timed_program

    def timed(draw) -> dict:
        build_s[0], begun = 0.0, time.perf_counter()
        draw()
        return {"s": time.perf_counter() - begun, "build_s": build_s[0]}

    begun = time.perf_counter()
    renderer = clshade.Renderer(scene, device=device or None)
    renderer_s = time.perf_counter() - begun
    first = timed(lambda: renderer.render(method="phong", model="phong", dtype=np.uint8))
    first["s"] += renderer_s
    steady = timed(lambda: renderer.render(method="phong", model="phong", dtype=np.uint8))["s"]
    switches = {f"{method}/{model}": timed(lambda: renderer.render(method=method, model=model, dtype=np.uint8))
                for method, model in SWITCHES}
    print(json.dumps({"import_s": import_s, "renderer_s": renderer_s, "first": first, "steady_s": steady,
                      "switches": switches, "device": renderer.device.info.label,
                      "triangles": renderer.n_tris}))


def measure(tree: Optional[Path], args: argparse.Namespace, caches: Path) -> dict:
    """One process of `tree`'s clshade (None: the installed one) with these cache folders."""
    env = {**os.environ, "POCL_CACHE_DIR": str(caches / "pocl"), "XDG_CACHE_HOME": str(caches / "xdg")}
    if tree is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(tree), env.get("PYTHONPATH", "")])
    done = subprocess.run([sys.executable, str(HERE), "--child", args.source, args.size, args.device or ""],
                          env=env, capture_output=True, text=True, timeout=CHILD_TIMEOUT_S)
    if done.returncode != 0:
        raise SystemExit(f"cold_start: the measured process failed:\n{done.stderr[-2000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def cold_and_warm(tree: Optional[Path], args: argparse.Namespace) -> tuple[dict, dict]:
    with tempfile.TemporaryDirectory() as caches:
        cold = measure(tree, args, Path(caches))
        warm = measure(tree, args, Path(caches))
    return cold, warm


def worktree(rev: str, folder: Path) -> Path:
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-f", str(folder), rev], check=True,
                   capture_output=True)
    return folder


def spread(values: list[float]) -> str:
    return (f"{statistics.median(values):.2f}" if len(values) == 1 else
            f"{statistics.median(values):.2f} ({min(values):.2f}-{max(values):.2f})")


def table(label: str, runs: list[tuple[dict, dict]]) -> list[str]:
    colds, warms = [cold for cold, _ in runs], [warm for _, warm in runs]
    rows = [("import clshade", [c["import_s"] for c in colds], [w["import_s"] for w in warms]),
            ("Renderer(scene) to the first Phong image", [c["first"]["s"] for c in colds],
             [w["first"]["s"] for w in warms]),
            ("  of which kernel builds", [c["first"]["build_s"] for c in colds],
             [w["first"]["build_s"] for w in warms]),
            ("  of which first launches and the frame", [c["first"]["s"] - c["first"]["build_s"] - c["renderer_s"]
                                                         for c in colds],
             [w["first"]["s"] - w["first"]["build_s"] - w["renderer_s"] for w in warms])]
    for name in colds[0]["switches"]:
        rows.append((f"switch to {name}", [c["switches"][name]["s"] for c in colds],
                     [w["switches"][name]["s"] for w in warms]))
        rows.append(("  of which kernel builds", [c["switches"][name]["build_s"] for c in colds],
                     [w["switches"][name]["build_s"] for w in warms]))
    rows.append(("a steady frame", [c["steady_s"] for c in colds], [w["steady_s"] for w in warms]))
    lines = [f"### {label}", "", "| seconds | cold (empty caches) | warm (second process) |", "| --- | ---: | ---: |"]
    lines += [f"| {name} | {spread(cold)} | {spread(warm)} |" for name, cold, warm in rows]
    return lines + [""]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    parser.add_argument("--mesh", type=Path, default=DEFAULT_MESH,
                        help=f"a mesh file in bench/scaling.py's scene, or a scene file (default {DEFAULT_MESH}; "
                             f"the built-in scene where it is absent)")
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--device", help="a device index or name (default: clshade's choice)")
    parser.add_argument("--runs", type=int, default=3, help="cold-and-warm pairs per revision (default 3)")
    parser.add_argument("--base", help="also measure this git revision, taking turns with the working tree")
    args = parser.parse_args()
    if args.child:
        child(*args.child)
        return 0
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    args.source = str(args.mesh.resolve()) if args.mesh.is_file() else ""
    trees: dict[str, Optional[Path]] = {"working tree": REPO}
    with tempfile.TemporaryDirectory() as folder:
        if args.base:
            trees = {f"base {args.base}": worktree(args.base, Path(folder) / "base"), **trees}
        try:
            runs: dict[str, list] = {label: [] for label in trees}
            for _ in range(args.runs):
                for label, tree in trees.items():
                    runs[label].append(cold_and_warm(tree, args))
        finally:
            if args.base:
                subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(Path(folder) / "base")],
                               capture_output=True)
    sample = next(iter(runs.values()))[0][0]
    from clshade.timing import machine_description
    scene = Path(args.source).name if args.source else "the built-in scene"
    print(f"machine: {machine_description(sample['device'])}")
    print(f"scene: {scene} ({sample['triangles']} triangles) at {args.size}, three lights; seconds, median "
          f"(range) of {args.runs} runs")
    print()
    for label, pairs in runs.items():
        print("\n".join(table(label, pairs)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
