"""How each OpenCL device does with clshade's kernels: builds, first frame cold and warm, steady frame times, agreement
with the float64 reference, what its compiler's vectorizer did, and where a frame's device time goes.

    python bench/devices.py [MESH_OR_SCENE] [--up-axis y|z] [--size 1920x1080] [--rounds 3] [--frames 10]
                            [--first-runs 2] [--out FILE]

MESH_OR_SCENE: a scene file (.toml), or a mesh file drawn in a scene built here (fitted into [-1, 1]^3, turned
z-up to y-up with --up-axis z, seen from the front under bench/scaling.py's three lights). Default:
../shared/meshes/ogre.obj (124k triangles); `../shared/meshes/nefertiti.obj --up-axis z` is the other scan.
For every non-simulator device (clshade.device.list_devices()), each measured in its own processes:

- first frame: a child process from `Renderer(scene)` to the first 8-bit Phong image, at --size. "cold": PoCL's
  cache (POCL_CACHE_DIR) a new empty folder and pyopencl's binary cache off (PYOPENCL_NO_CACHE=1); "warm": the same
  command again, PoCL's cache kept. Intel's CPU runtime keeps no cache of its own (it hands binaries back through
  CL_PROGRAM_BINARIES for the application to keep), so there warm is cold; pyopencl keeps those binaries for
  implementations other than PoCL, so "pyopencl cache" runs it twice more with that cache on (in a new folder,
  XDG_CACHE_HOME) and reports the second. Each is the median of --first-runs runs; build times are those of
  ComputeDevice.program (PoCL compiles a kernel's work-group function at its first launch, inside the frame);
- steady frames: flat, Gouraud and Phong at --size, dtype=numpy.uint8 (clshade.timing.frame_times_ms: warmed up,
  readback included); one worker process per device, the devices taking turns: --rounds rounds of --frames frames
  per method, the order rotated each round. Medians over all rounds, and each device's ratio to the default device
  (clshade.device.choose_device()), with the range of the rounds' own ratios;
- agreement: the 128x128 crop where the frame is most covered (clshade.choose.densest_crop), each method's float32
  colour and the triangle ids against clshade.reference (clshade.compare.match_frames): pixels whose triangle
  differs, and the largest colour difference where the triangles agree;
- the programs built (ComputeDevice.builds) after the three methods' frames, the vectorizer's decision per kernel
  where the build log states one (Intel's compiler does), and per-stage device times of one Phong frame
  (profiling events: median of 5 frames). The workers build from source (PYOPENCL_NO_CACHE=1), so that the
  build logs hold the compiler's remarks.

This file: the scene, and the parent, which runs the children, holds their images to the reference and prints the
report. The children run bench/devices_child.py; the report's tables are bench/devices_report.py's.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from typing import Optional

import numpy as np

import clshade
from clshade.compare import match_frames
from clshade.device import DeviceInfo, list_devices
from clshade.device_choice import choose_device
from clshade.scene import METHODS
from clshade.scenefile import parse_size, scene_from_table
from devices_report import STAGE_FRAMES, report
from scaling import SCENE

HERE = Path(__file__).resolve()
CHILD = HERE.parent / "devices_child.py"   # what a device's processes run; it imports make_scene from here
REPO = HERE.parent.parent

DEFAULT_MESH = REPO.parent / "shared" / "meshes" / "ogre.obj"
EYE = (0.0, 0.3, 2.2)
Z_UP_TO_Y_UP = [[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
CHILD_TIMEOUT_S = 300


# -- the scene ------------------------------------------------------------------------------------------------

def make_scene(source: str, size: str, up_axis: str) -> clshade.Scene:
    """A scene file as it is (at `size`), or a mesh file in bench/scaling.py's scene: fitted, turned y-up."""
    path = Path(source).resolve()
    width, height = parse_size(size)
    if path.suffix == ".toml":
        return clshade.load_scene(path).with_options(size=(width, height))
    table = tomllib.loads(SCENE.format(width=width, height=height, eye=list(EYE), mesh=path))
    table["mesh"][0]["fit"] = True
    if up_axis == "z":
        table["mesh"][0]["matrix"] = Z_UP_TO_Y_UP
    return scene_from_table(table, path.with_suffix(".toml"))


# -- running the children -------------------------------------------------------------------------------------

class WorkerProcess:
    """A device's worker (bench/devices_child.py --worker), asked one command at a time."""

    def __init__(self, args: argparse.Namespace, info: DeviceInfo, log_folder: Path):
        self.info = info
        self.log = open(log_folder / f"worker-{info.index}.log", "w")
        # pyopencl's binary cache and clshade's off: every program is built from source, so that its build log
        # holds the compiler's remarks (a program loaded from a cached binary has none)
        self.process = subprocess.Popen(
            [sys.executable, str(CHILD), "--worker", str(info.index), *child_scene_args(args)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self.log, text=True,
            env={**os.environ, "PYOPENCL_NO_CACHE": "1", "CLSHADE_CACHE_DIR": ""})
        self.failed: Optional[str] = None

    def read(self) -> dict:
        line = self.process.stdout.readline()
        if not line:
            self.failed = self.failed or f"worker exited (rc {self.process.wait()}); see its stderr"
            return {"error": self.failed}
        reply = json.loads(line)
        return reply

    def ask(self, command: str, **arguments) -> dict:
        if self.failed:
            return {"error": self.failed}
        self.process.stdin.write(json.dumps({"command": command, **arguments}) + "\n")
        self.process.stdin.flush()
        return self.read()

    def close(self) -> None:
        if self.process.poll() is None:
            self.process.stdin.close()
            self.process.wait(timeout=60)
        self.log.close()


def child_scene_args(args: argparse.Namespace) -> list[str]:
    return [str(args.scene), "--size", args.size, "--up-axis", args.up_axis]


# -- the measurements -----------------------------------------------------------------------------------------

def first_frames(args: argparse.Namespace, devices: list[DeviceInfo], failures: dict) -> dict:
    """{index: {"cold": result, "warm": result, "pyopencl": result or None}}, each the median run's numbers."""
    from pyopencl.characterize import has_src_build_cache

    def run(info: DeviceInfo, env: dict) -> Optional[dict]:
        command = [sys.executable, str(CHILD), "--first-frame", str(info.index), *child_scene_args(args)]
        try:
            done = subprocess.run(command, env=env, capture_output=True, text=True, timeout=CHILD_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            failures.setdefault(info.index, []).append(f"first frame: no image after {CHILD_TIMEOUT_S} s")
            return None
        if done.returncode != 0:
            last = (done.stderr.strip().splitlines() or ["(no output)"])[-1]
            failures.setdefault(info.index, []).append(f"first frame: rc {done.returncode}: {last}")
            return None
        return json.loads(done.stdout.strip().splitlines()[-1])

    base = {key: value for key, value in os.environ.items() if key not in ("PYOPENCL_NO_CACHE", "CLSHADE_CACHE_DIR")}
    runs: dict[int, dict[str, list]] = {info.index: {"cold": [], "warm": [], "pyopencl": []} for info in devices}
    for _ in range(args.first_runs):
        with tempfile.TemporaryDirectory() as folder:
            nocache = {**base, "POCL_CACHE_DIR": f"{folder}/pocl", "XDG_CACHE_HOME": f"{folder}/xdg",
                       "PYOPENCL_NO_CACHE": "1"}
            for phase in ("cold", "warm"):   # every device cold, then every device again
                for info in devices:
                    runs[info.index][phase].append(run(info, nocache))
            for info in devices:
                if has_src_build_cache(info.device):
                    continue   # PoCL: pyopencl builds from source and leaves the caching to PoCL
                cached = {**base, "POCL_CACHE_DIR": f"{folder}/pocl2-{info.index}",
                          "XDG_CACHE_HOME": f"{folder}/xdg2-{info.index}"}
                run(info, cached)   # fills pyopencl's cache
                runs[info.index]["pyopencl"].append(run(info, cached))

    def median_run(results: list) -> Optional[dict]:
        results = sorted((r for r in results if r), key=lambda r: r["first_s"])
        return results[(len(results) - 1) // 2] if results else None

    return {index: {phase: median_run(results) for phase, results in phases.items()}
            for index, phases in runs.items()}


def steady_frames(args: argparse.Namespace, workers: list[WorkerProcess], failures: dict) -> dict:
    """{index: {method: [each round's times]}}, the workers taking turns, the order rotated each round."""
    times = {w.info.index: {method: [] for method in METHODS} for w in workers}
    for round_index in range(args.rounds):
        order = workers[round_index % len(workers):] + workers[:round_index % len(workers)]
        for worker in order:
            for method in METHODS:
                reply = worker.ask("frames", method=method, frames=args.frames)
                if "error" in reply:
                    failures.setdefault(worker.info.index, []).append(f"{method} frames: {reply['error']}")
                    continue
                times[worker.info.index][method].append(reply["times"])
        print(f"devices: round {round_index + 1} of {args.rounds} done", file=sys.stderr, flush=True)
    return times


def agreement(scene: clshade.Scene, crop: tuple, replies: dict) -> dict:
    """{index: {method: Match}} against the float64 reference (rasterized once, shaded per method)."""
    from clshade.reference import rasterize_reference, shade_reference
    visibility = rasterize_reference(scene, crop=crop)
    references = {method: shade_reference(scene, visibility, method=method) for method in METHODS}
    out = {}
    for index, files in replies.items():
        ids = np.load(files["ids"])
        out[index] = {method: match_frames(np.load(files[method]), ids, references[method], visibility.triangle)
                      for method in METHODS}
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", type=Path, default=DEFAULT_MESH,
                        help=f"a scene file (.toml) or a mesh file (default {DEFAULT_MESH})")
    parser.add_argument("--up-axis", choices=("y", "z"), default="y", help="a mesh file's up axis (default y)")
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--rounds", type=int, default=3, help="turns each device takes (default 3)")
    parser.add_argument("--frames", type=int, default=10, help="frames per method, device and round (default 10)")
    parser.add_argument("--first-runs", type=int, default=2, help="runs of each first-frame case (default 2)")
    parser.add_argument("--out", type=Path, help="also write the report here (markdown)")
    args = parser.parse_args()
    if min(args.rounds, args.frames, args.first_runs) < 1:
        parser.error("--rounds, --frames and --first-runs must be at least 1")
    if not args.scene.is_file():
        parser.error(f"{args.scene}: no such file")

    start, load_start = time.perf_counter(), os.getloadavg()[0]
    scene = make_scene(str(args.scene), args.size, args.up_axis)
    devices = [info for info in list_devices() if not info.is_simulator]
    default = choose_device()
    devices.sort(key=lambda info: (info.index != default.index, info.index))
    failures: dict[int, list[str]] = {}
    print(f"devices: {len(devices)} devices, default [{default.index}]; first frames ...", file=sys.stderr, flush=True)
    first = first_frames(args, devices, failures)

    with tempfile.TemporaryDirectory() as folder:
        print("devices: starting the workers ...", file=sys.stderr, flush=True)
        workers = [WorkerProcess(args, info, Path(folder)) for info in devices]
        live = []
        for worker in workers:   # each builds and uploads its scene meanwhile
            reply = worker.read()
            if "error" in reply:
                failures.setdefault(worker.info.index, []).append(f"worker: {reply['error']}")
                worker.failed = reply["error"]
            else:
                live.append(worker)
        times = steady_frames(args, live, failures)
        builds = {w.info.index: w.ask("builds").get("builds", "—") for w in live}
        decisions = {w.info.index: w.ask("vectorizer").get("decisions", {}) for w in live}
        default_worker = next((w for w in live if w.info.index == default.index), live[0])
        crop = tuple(default_worker.ask("crop")["crop"])
        replies = {}
        for worker in live:
            reply = worker.ask("match", crop=list(crop), folder=folder)
            if "error" in reply:
                failures.setdefault(worker.info.index, []).append(f"agreement: {reply['error']}")
            else:
                replies[worker.info.index] = reply
        print("devices: the reference ...", file=sys.stderr, flush=True)
        matches = agreement(scene, crop, replies)
        stages = {}
        for worker in live:
            reply = worker.ask("stages", frames=STAGE_FRAMES)
            if "error" in reply:
                failures.setdefault(worker.info.index, []).append(f"stage times: {reply['error']}")
            else:
                stages[worker.info.index] = reply
        for worker in workers:
            worker.close()
            if worker.failed:
                log = (Path(folder) / f"worker-{worker.info.index}.log").read_text().strip().splitlines()
                failures.setdefault(worker.info.index, []).append(f"worker stderr: {log[-1:] or '(empty)'}")
    text = report(args, scene, devices, default, first, times, builds, matches, crop, decisions, stages, failures,
                  time.perf_counter() - start, (load_start, os.getloadavg()[0]))
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
