"""What runs in one device's own process for bench/devices.py: the first frame from a fresh start, and the worker
that answers the parent's commands (steady frames, builds, the crop, the crop's images, the vectorizer's decisions,
per-stage device times), one JSON line each way. Started by bench/devices.py, never by hand:

    python bench/devices_child.py (--first-frame INDEX | --worker INDEX) SCENE --size WxH --up-axis y|z
"""
from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import clshade
from clshade.device import ComputeDevice, list_devices
from clshade.scene import METHODS
from clshade.stages import stages_of
from clshade.timing import frame_times_ms, warm_up
from devices import make_scene

METHOD_LABELS = {"flat": "flat", "gouraud": "Gouraud", "phong": "Phong"}


def first_frame_child(source: str, size: str, up_axis: str, index: int) -> None:
    """Prints {"first_s", "builds", "build_s": {file: s}} for Renderer(scene) to the first Phong image."""
    scene = make_scene(source, size, up_axis)   # reading the mesh is not timed
    build_s: dict[str, float] = {}
    original = ComputeDevice.program

    def timed_program(self, file_name, options):
        before, start = self.builds, time.perf_counter()
        program = original(self, file_name, options)
        if self.builds > before:
            build_s[file_name] = build_s.get(file_name, 0.0) + time.perf_counter() - start
        return program

    ComputeDevice.program = timed_program
    start = time.perf_counter()
    renderer = clshade.Renderer(scene, device=str(index))
    renderer.render(method="phong", dtype=np.uint8)
    first_s = time.perf_counter() - start
    print(json.dumps({"first_s": first_s, "builds": renderer.device.builds, "build_s": build_s}))


class Worker:
    """The commands a device's worker process answers, one JSON line each way."""

    def __init__(self, source: str, size: str, up_axis: str, index: int):
        self.scene = make_scene(source, size, up_axis)
        self.info = list_devices()[index]
        self.renderer = clshade.Renderer(self.scene, device=self.info)

    def frames(self, method: str, frames: int) -> dict:
        return {"times": frame_times_ms(self.renderer, frames, method=method)}

    def builds(self) -> dict:
        return {"builds": self.renderer.device.builds}

    def crop(self) -> dict:
        from clshade.choose import densest_crop
        return {"crop": list(densest_crop(self.scene, self.renderer.device))}

    def match(self, crop: list, folder: str) -> dict:
        probe = clshade.Renderer(self.scene, device=self.renderer.device, crop=tuple(crop))
        files = {}
        for method in METHODS:
            files[method] = str(Path(folder) / f"{self.info.index}-{method}.npy")
            np.save(files[method], probe.render(method=method))
        files["ids"] = str(Path(folder) / f"{self.info.index}-ids.npy")
        np.save(files["ids"], probe.triangle_ids())
        return files

    def vectorizer(self) -> dict:
        """Each kernel's final decision as the build log states it ('Kernel "name" was ...'), per method."""
        import pyopencl as cl
        decisions: dict[str, str] = {}
        for method in METHODS:
            variant = self.renderer.variant(method=method, dtype=np.uint8)
            for file_name, options in sorted({(stage.source, tuple(stage.options(variant, ("color",))))
                                              for stage in stages_of(variant)}):
                program = self.renderer.device.program(file_name, options)   # built already: no new build
                log = program.get_build_info(self.info.device, cl.program_build_info.LOG)
                for kernel, decision in re.findall(r'Kernel "(\w+)" was ([^\n]+)', log):
                    name = f"{kernel} ({METHOD_LABELS[method]})" if file_name == "raster.cl" else kernel
                    decisions.setdefault(name, decision.strip())
        return {"decisions": decisions}

    def stages(self, frames: int) -> dict:
        """Per-stage device times of a Phong frame (a profiling queue), and the frames' wall time: medians."""
        renderer = clshade.Renderer(self.scene, device=ComputeDevice(self.info, profile=True))
        warm_up(lambda: renderer.render(method="phong", dtype=np.uint8))
        samples, walls = [], []
        for _ in range(frames):
            start = time.perf_counter()
            renderer.render(method="phong", dtype=np.uint8)
            walls.append((time.perf_counter() - start) * 1e3)
            samples.append(renderer.stage_times_ms())
        stages = {stage: statistics.median(sample.get(stage, 0.0) for sample in samples)
                  for stage in {stage for sample in samples for stage in sample}}
        return {"stages": stages, "frame_ms": statistics.median(walls)}


def worker_main(source: str, size: str, up_axis: str, index: int) -> None:
    replies = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)   # whatever a runtime prints goes to stderr, never into the replies
    sys.stdout = sys.stderr
    try:
        worker = Worker(source, size, up_axis, index)
        replies.write(json.dumps({"ready": True}) + "\n")
    except Exception as error:   # noqa: BLE001 - reported, with its message, by the parent
        replies.write(json.dumps({"error": f"{type(error).__name__}: {error}"}) + "\n")
        replies.flush()
        return
    replies.flush()
    for line in sys.stdin:
        command = json.loads(line)
        name = command.pop("command")
        try:
            reply = getattr(worker, name)(**command)
        except Exception as error:   # noqa: BLE001
            reply = {"error": f"{type(error).__name__}: {error}"}
        replies.write(json.dumps(reply) + "\n")
        replies.flush()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    role = parser.add_mutually_exclusive_group(required=True)
    role.add_argument("--worker", type=int, metavar="INDEX", help="answer the parent's commands on stdin")
    role.add_argument("--first-frame", type=int, metavar="INDEX", help="time Renderer(scene) to the first image")
    parser.add_argument("scene")
    parser.add_argument("--size", required=True)
    parser.add_argument("--up-axis", choices=("y", "z"), required=True)
    args = parser.parse_args()
    if args.worker is not None:
        worker_main(args.scene, args.size, args.up_axis, args.worker)
    else:
        first_frame_child(args.scene, args.size, args.up_axis, args.first_frame)
    return 0


if __name__ == "__main__":
    sys.exit(main())
