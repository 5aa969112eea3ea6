"""How the cost of a frame grows: time per frame against triangle count and against pixel count, with the
device time of each stage (OpenCL profiling events) and OpenGL on llvmpipe beside it.

    python bench/scaling.py [--out docs/performance] [--frames 5] [--device N] [--quick]

Scenes are generated: a UV sphere of N triangles filling most of the frame, three lights (ambient, point,
directional), Phong shading. Writes DIR/scaling.md (tables), DIR/scaling.csv and DIR/scaling.png (log-log).
"""
from __future__ import annotations

import argparse
import csv
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib
import numpy as np
import trimesh

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import clshade  # noqa: E402
from clshade.device import ComputeDevice
from clshade.device_choice import choose_device  # noqa: E402
from clshade.procedural import uv_sphere  # noqa: E402
from clshade.timing import frame_times_ms, machine_description  # noqa: E402

PEER = Path(__file__).resolve().parent / "gl_peer.py"
STAGES = ("transform", "setup", "bin", "raster+shade", "readback")   # Phong shading: no light stage
TRIANGLES = (1_000, 4_000, 16_000, 64_000, 256_000, 1_000_000, 4_000_000)
MEGAPIXELS = (0.1, 0.5, 2.0, 8.0)
SCENE = """
[output]
width = {width}
height = {height}
background = [0.05, 0.05, 0.08]
[camera]
eye = {eye}
target = [0.0, 0.0, 0.0]
fov_y = 50
[shading]
method = "phong"
[[mesh]]
path = "{mesh}"
[mesh.material]
kd = [0.7, 0.4, 0.3]
ks = [0.5, 0.5, 0.5]
shininess = 40
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 3.0, 3.0]
attenuation = [1.0, 0.05, 0.01]
[[light]]
type = "directional"
direction = [-1.0, 0.5, 0.5]
color = [0.3, 0.3, 0.5]
"""


def sphere_file(folder: Path, triangles: int) -> Path:
    stacks = max(4, int(round((triangles / 4) ** 0.5)))
    positions, faces = uv_sphere(stacks, 2 * stacks)
    path = folder / f"sphere-{len(faces)}.ply"
    if not path.exists():
        trimesh.Trimesh(positions, faces, process=False).export(path)
    return path


def scene_file(folder: Path, mesh: Path, width: int, height: int, eye=(0.0, 0.4, 2.6)) -> Path:
    path = folder / f"{mesh.stem}-{width}x{height}.toml"
    path.write_text(SCENE.format(width=width, height=height, mesh=mesh.name, eye=list(eye)))
    return path


def size_of(megapixels: float) -> tuple[int, int]:
    height = int(round((megapixels * 1e6 * 9 / 16) ** 0.5))
    return int(round(height * 16 / 9)), height


def measure(scene_path: Path, compute: ComputeDevice, frames: int) -> dict:
    scene = clshade.load_scene(scene_path)
    renderer = clshade.Renderer(scene, device=compute)
    total = statistics.median(frame_times_ms(renderer, frames))
    renderer.render(dtype=np.uint8)
    stages = renderer.stage_times_ms()
    peer = subprocess.run([sys.executable, str(PEER), str(scene_path), "--size",
                           f"{scene.output.width}x{scene.output.height}", "--methods", "phong", "--frames",
                           str(frames), "--out", str(scene_path.parent)], capture_output=True, text=True)
    result = json.loads(peer.stdout.strip().splitlines()[-1]) if peer.returncode == 0 and peer.stdout else {}
    llvmpipe = statistics.median(result["times"]["phong"]) if "times" in result else float("nan")
    return {"triangles": sum(len(m.faces) for m in scene.meshes), "pixels": scene.output.width * scene.output.height,
            "ms": total, "llvmpipe_ms": llvmpipe, **{f"{s}_ms": stages.get(s, 0.0) for s in STAGES}}


def write(rows: list[dict], out: Path, header: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "scaling.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    lines = [header, ""]
    for sweep in ("triangles", "pixels"):
        lines += [f"## Against {sweep} ({'1920x1080' if sweep == 'triangles' else '64k triangles'})", "",
                  "| triangles | megapixels | ms | llvmpipe ms | ratio | " + " | ".join(STAGES) + " |",
                  "| ---: | ---: | ---: | ---: | ---: | " + " | ".join("---:" for _ in STAGES) + " |"]
        for r in (r for r in rows if r["sweep"] == sweep):
            lines.append(f"| {r['triangles']} | {r['pixels'] / 1e6:.2f} | {r['ms']:.1f} | {r['llvmpipe_ms']:.1f} | "
                         f"{r['ms'] / r['llvmpipe_ms']:.2f} | " + " | ".join(f"{r[f'{s}_ms']:.2f}" for s in STAGES)
                         + " |")
        lines.append("")
    (out / "scaling.md").write_text("\n".join(lines))
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.2), dpi=80)
    for ax, sweep, key, label in ((axes[0], "triangles", "triangles", "triangles"),
                                  (axes[1], "pixels", "pixels", "pixels")):
        sub = [r for r in rows if r["sweep"] == sweep]
        x = [r[key] for r in sub]
        ax.loglog(x, [r["ms"] for r in sub], "o-", label="clshade (frame)")
        ax.loglog(x, [r["llvmpipe_ms"] for r in sub], "s--", label="llvmpipe (frame)")
        for stage in STAGES:
            ax.loglog(x, [max(r[f"{stage}_ms"], 1e-3) for r in sub], ":", label=stage)
        ax.set_xlabel(label)
        ax.set_ylabel("ms per frame")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    figure.tight_layout()
    figure.savefig(out / "scaling.png")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("docs/performance"))
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--device")
    parser.add_argument("--quick", action="store_true", help="the small half of each sweep only")
    args = parser.parse_args()
    compute = ComputeDevice(choose_device(args.device), profile=True)
    triangles = TRIANGLES[:4] if args.quick else TRIANGLES
    megapixels = MEGAPIXELS[:2] if args.quick else MEGAPIXELS
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        for n in triangles:
            rows.append({"sweep": "triangles", **measure(scene_file(folder, sphere_file(folder, n), 1920, 1080),
                                                          compute, args.frames)})
            print(rows[-1], flush=True)
        for mp in megapixels:
            rows.append({"sweep": "pixels", **measure(scene_file(folder, sphere_file(folder, 64_000), *size_of(mp)),
                                                       compute, args.frames)})
            print(rows[-1], flush=True)
    header = (f"# Scaling\n\nmachine: {machine_description(compute.info.label)}; Phong shading, three lights; "
              f"median of {args.frames} frames, readback included; stage columns are device time from OpenCL "
              f"profiling events (ms).")
    write(rows, args.out, header)


if __name__ == "__main__":
    main()
