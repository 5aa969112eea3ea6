"""bench/devices.py's report: the markdown tables of its measurements (steady frames, first frames, builds and
agreement per device; device time per stage; the vectorizer's decisions) and the failures, from the numbers the
parent gathered. Imports nothing of bench/devices.py, which imports it."""
from __future__ import annotations

import statistics
import time
from typing import Optional

from clshade.device import DeviceInfo
from clshade.scene import METHODS
from clshade.timing import machine_description

STAGES = ("transform", "light", "setup", "bin", "raster+shade", "readback")
STAGE_FRAMES = 5   # the stage table's medians are over this many Phong frames


def fmt(value: Optional[float], digits: int = 2, suffix: str = "") -> str:
    return "—" if value is None else f"{value:.{digits}f}{suffix}"


def short_label(info: DeviceInfo) -> str:
    if info.pocl_version:
        return f"[{info.index}] PoCL {'.'.join(map(str, info.pocl_version))}"
    return f"[{info.index}] {info.platform.split(' OpenCL')[0]}"


def report(args, scene, devices, default, first, times, builds, matches, crop, decisions, stages, failures,
           wall_s, loads) -> str:
    """The whole report, markdown; each argument as bench/devices.py's main() gathers it."""
    triangles = sum(len(mesh.faces) for mesh in scene.meshes)
    lines = [f"scene: {args.scene.name} ({triangles} triangles) at {args.size}; default device "
             f"[{default.index}]; run {time.strftime('%Y-%m-%d %H:%M')}, {wall_s / 60:.1f} min",
             f"machine: {machine_description(default.label)}; load average {loads[0]:.2f} at the start, "
             f"{loads[1]:.2f} at the end", ""]
    lines += ["devices:"] + [f"- {short_label(info)}: {info.label}" for info in devices] + [""]

    default_medians = {method: statistics.median(t for r in times[default.index][method] for t in r)
                       if times[default.index][method] else None for method in METHODS}
    lines += [f"Steady frames: medians of {args.rounds} rounds x {args.frames} frames (uint8, readback included), "
              f"ratio to [{default.index}] (per round: the range of the rounds' own ratios). First frame: "
              f"Renderer(scene) to the first Phong image, s (median of {args.first_runs}); builds: programs "
              f"after the three methods' frames; raster build: ComputeDevice.program('raster.cl') in the cold "
              f"run, s. Agreement on the {crop[2]}x{crop[3]} crop at ({crop[0]}, {crop[1]}): pixels whose "
              f"triangle differs from the reference's / max abs colour difference where they agree "
              f"(flat, Gouraud, Phong).", "",
              "| device | flat ms | Gouraud ms | Phong ms | first frame cold | warm | pyopencl cache | builds "
              "| raster build cold / warm | ids differ | max abs |",
              "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for info in devices:
        cells = [short_label(info)]
        for method in METHODS:
            rounds = times[info.index][method]
            if not rounds or default_medians[method] is None:
                cells.append("fails")
                continue
            median = statistics.median(t for r in rounds for t in r)
            if info.index == default.index:
                cells.append(f"{median:.1f} (1)")
                continue
            per_round = [statistics.median(mine) / statistics.median(theirs)
                         for mine, theirs in zip(rounds, times[default.index][method])]
            cells.append(f"{median:.1f} ({median / default_medians[method]:.2f}, "
                         f"{min(per_round):.2f}-{max(per_round):.2f})")
        phases = first[info.index]
        cells += [fmt(phases["cold"] and phases["cold"]["first_s"]), fmt(phases["warm"] and phases["warm"]["first_s"]),
                  fmt(phases["pyopencl"]["first_s"]) if phases["pyopencl"] else "n/a"]
        cells.append(str(builds.get(info.index, "—")))
        raster = [phases[p]["build_s"].get("raster.cl") if phases[p] else None for p in ("cold", "warm")]
        cells.append(f"{fmt(raster[0])} / {fmt(raster[1])}")
        match = matches.get(info.index)
        if match:
            cells.append(str(match["phong"].id_mismatches))
            cells.append(", ".join(f"{match[m].max_abs:.1e}" for m in METHODS))
        else:
            cells += ["—", "—"]
        lines.append("| " + " | ".join(cells) + " |")

    lines += ["", f"Device time per stage of one Phong frame, ms (profiling queue, median of {STAGE_FRAMES}; "
                  f"'frame' is the wall time of the same frames):", "",
              "| device | " + " | ".join(STAGES) + " | sum | frame |", "| --- |" + " ---: |" * (len(STAGES) + 2)]
    for info in devices:
        if info.index not in stages:
            continue
        s = stages[info.index]
        lines.append(f"| {short_label(info)} | " + " | ".join(fmt(s['stages'].get(stage), 2) if stage in s['stages']
                                                           else "—" for stage in STAGES)
                     + f" | {sum(s['stages'].values()):.2f} | {s['frame_ms']:.2f} |")

    kernels = sorted({kernel for d in decisions.values() for kernel in d})
    if kernels:
        lines += ["", "Vectorizer decisions stated in the build logs (final, per kernel; '—': the log states none):",
                  "", "| kernel | " + " | ".join(short_label(info) for info in devices) + " |",
                  "| --- |" + " --- |" * len(devices)]
        for kernel in kernels:
            lines.append(f"| {kernel} | " + " | ".join(decisions.get(info.index, {}).get(kernel, "—")
                                                      for info in devices) + " |")
    if failures:
        lines += ["", "Failures:"] + [f"- {short_label(info)}: {message}" for info in devices
                                      for message in failures.get(info.index, [])]
    return "\n".join(lines)
