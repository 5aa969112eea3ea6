"""Cold start: what a fresh machine or CI runner waits for before clshade draws, with every kernel cache empty.

    python bench/cold_start.py [--mesh ../shared/meshes/ogre.obj] [--size 1920x1080] [--device N] [--runs 3]
                               [--base REV]

Each measurement is a new process given an empty PoCL cache (POCL_CACHE_DIR) and an empty XDG_CACHE_HOME
(pyopencl's binary cache, which serves Intel's runtime, and clshade's own), as a fresh runner has them. In it:
`import clshade`; the scene loaded (not timed); Renderer(scene) to the first 8-bit Phong image; then the first
frame of each other method and model on the same Renderer (a switch); then the same first frame once more in a
second process that finds the caches the first one filled (warm); then, where the revision has `clshade warm`,
once more after clshade.warm.warm() kept the scene's binaries, in a process whose PoCL cache is empty (a runner
that kept clshade's cache only). Build times are ComputeDevice.program's (clBuildProgram or a kept binary read
back); the rest of a first frame is, on PoCL, mostly the first launches, where PoCL compiles each kernel's
work-group function. --base REV measures that revision too, in the same run, the two taking turns.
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


def measured_scene(source: str, size: str):
    """The mesh (or scene file) in bench/devices.py's scene at `size`, else the built-in scene."""
    import clshade
    sys.path.insert(0, str(HERE.parent))
    from devices import make_scene
    return make_scene(source, size, "y") if source else clshade.default_scene(*map(int, size.split("x")))


def warm_child(source: str, size: str, device: str) -> None:
    """Keeps the scene's binaries with clshade.warm (prints nothing where the revision has none)."""
    import clshade
    # asked of the package's folder: an editable install of another revision would answer an import
    if not (Path(clshade.__file__).parent / "warm.py").exists():
        return
    from clshade.warm import warm
    from clshade.device_choice import choose_device
    scene = measured_scene(source, size)
    for _ in warm([scene], [choose_device(device or None)]):
        pass
    print("kept")


def child(source: str, size: str, device: str) -> None:
    """In the measured process: prints one JSON line of seconds."""
    start = time.perf_counter()
    import numpy as np

    import clshade
    from clshade.device import ComputeDevice
    import_s = time.perf_counter() - start
    scene = measured_scene(source, size)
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


def measure(tree: Optional[Path], args: argparse.Namespace, caches: Path, pocl: str = "pocl",
            mode: str = "--child") -> Optional[dict]:
    """One process of `tree`'s clshade with these cache folders: its JSON line (None: it printed none)."""
    env = {**os.environ, "POCL_CACHE_DIR": str(caches / pocl), "XDG_CACHE_HOME": str(caches / "xdg")}
    env.pop("CLSHADE_CACHE_DIR", None)   # clshade's binaries go under XDG_CACHE_HOME
    if tree is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(tree), env.get("PYTHONPATH", "")])
    done = subprocess.run([sys.executable, str(HERE), mode, args.source, args.size, args.device or ""],
                          env=env, capture_output=True, text=True, timeout=CHILD_TIMEOUT_S)
    if done.returncode != 0:
        raise SystemExit(f"cold_start: the measured process failed:\n{done.stderr[-2000:]}")
    lines = done.stdout.strip().splitlines()
    return json.loads(lines[-1]) if lines and lines[-1].startswith("{") else None


def cold_warm_kept(tree: Optional[Path], args: argparse.Namespace) -> tuple[dict, dict, Optional[dict]]:
    """The cold process, the warm one after it, and one after clshade.warm with PoCL's cache empty again."""
    with tempfile.TemporaryDirectory() as caches:
        cold = measure(tree, args, Path(caches))
        warm = measure(tree, args, Path(caches))
        measure(tree, args, Path(caches), pocl="pocl-warm", mode="--warm-child")
        kept = measure(tree, args, Path(caches), pocl="pocl-empty")
        has_warm = any(Path(caches, "xdg", "clshade", "programs").glob("*.bin"))
    return cold, warm, kept if has_warm else None


def worktree(rev: str, folder: Path) -> Path:
    subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-f", str(folder), rev], check=True,
                   capture_output=True)
    return folder


def spread(values: list[float]) -> str:
    return (f"{statistics.median(values):.2f}" if len(values) == 1 else
            f"{statistics.median(values):.2f} ({min(values):.2f}-{max(values):.2f})")


ROWS = [("import clshade", lambda r: r["import_s"]),
        ("Renderer(scene) to the first Phong image", lambda r: r["first"]["s"]),
        ("  of which builds from source", lambda r: r["first"]["build_s"]),
        ("  of which the rest: first launches, binaries read back, the frame",
         lambda r: r["first"]["s"] - r["first"]["build_s"] - r["renderer_s"])]
ROWS += [row for name in (f"{method}/{model}" for method, model in SWITCHES)
         for row in ((f"switch to {name}", lambda r, n=name: r["switches"][n]["s"]),
                     ("  of which builds from source", lambda r, n=name: r["switches"][n]["build_s"]))]
ROWS += [("a steady frame", lambda r: r["steady_s"])]


def table(label: str, runs: list[tuple[dict, dict, Optional[dict]]]) -> list[str]:
    """The revision's rows: cold, warm and (where it has clshade.warm) after it, each a median (range)."""
    columns = [[run[k] for run in runs if run[k] is not None] for k in range(3)]
    lines = [f"### {label}", "", "| seconds | cold (empty caches) | warm (second process) | after `clshade warm`, "
             "PoCL's cache empty |", "| --- | ---: | ---: | ---: |"]
    for name, value in ROWS:
        cells = [spread([value(r) for r in column]) if column else "—" for column in columns]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return lines + [""]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--child", nargs=3, help=argparse.SUPPRESS)
    parser.add_argument("--warm-child", nargs=3, help=argparse.SUPPRESS)
    parser.add_argument("--mesh", type=Path, default=DEFAULT_MESH,
                        help=f"a mesh file in bench/scaling.py's scene, or a scene file (default {DEFAULT_MESH}; "
                             f"the built-in scene where it is absent)")
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--device", help="a device index or name (default: clshade's choice)")
    parser.add_argument("--runs", type=int, default=3, help="runs of the processes per revision (default 3)")
    parser.add_argument("--base", help="also measure this git revision, taking turns with the working tree")
    args = parser.parse_args()
    if args.child:
        child(*args.child)
        return 0
    if args.warm_child:
        warm_child(*args.warm_child)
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
                    runs[label].append(cold_warm_kept(tree, args))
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
