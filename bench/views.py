"""Many views of one scanned mesh: clshade's render_many against separate update() + render() calls and against
OpenGL on Mesa's llvmpipe drawing the same views in one GL context.

    pip install -e .[bench]        # moderngl; EGL and llvmpipe come from Mesa (see vs_llvmpipe.py)
    python bench/views.py [MESH] [--up-axis y|z] [--size 640x480] [--views 100] [--rounds 3] [--device N]
                          [--methods flat,gouraud,phong] [--csv FILE] [--stages]

The target (the issue's): 100 views of a ~70k-triangle scan at 640x480 in at most half the time llvmpipe takes for
the same 100 views in one GL context, and faster than 100 separate update() + render() calls. The views are
clshade.orbit(scene.camera, N): N cameras evenly spaced in azimuth about the target, the first the scene's own.
For flat, Gouraud and Phong shading (the default, accurate variant; dtype=numpy.uint8, so that the readback is
comparable with the peer's RGBA8 read), the total wall time of all N views, each read back into host memory, of

  (a) render_many: `renderer.render_many(cameras, method=m, dtype=numpy.uint8)`, one (N, H, W, 3) array;
  (b) separate:    `renderer.update(camera=c); renderer.render(method=m, dtype=numpy.uint8)` for each camera,
                   each image kept in a list (as (a) keeps them all);
  (c) llvmpipe:    bench/gl_peer.py --cameras: one GL context, the programs and vertex buffers made once, per view
                   the view-projection and eye uniforms written, the frame drawn and its RGBA8 pixels read.

The peer runs in a process of its own (llvmpipe's LLVM and PoCL's cannot share one), and the three take turns:
--rounds rounds of the peer's N views per method, then clshade's (a) and (b) per method (which of the two goes
first alternates by round), each warmed up in each round (clshade.timing.warm_up), so that a slow spell of a
shared machine falls on all of them. It prints the medians of the rounds' totals, the ratios (a)/(c) and (a)/(b)
of those medians with the range of the rounds' own ratios, and the SSIM of view 0 and of the middle view against
the peer's (and whether (a) and (b) gave the same bytes for them). --stages adds the device time per stage of
those two views (OpenCL profiling events, a second Renderer on a profiling queue).

MESH: a mesh file, drawn in bench/devices.py's scene (fitted into [-1, 1]^3, turned z-up to y-up with
--up-axis z, three lights), or a scene file (.toml), or "builtin". Default: ../shared/meshes/nefertiti.obj with
--up-axis z (100k triangles). No scan there is near the issue's ~70k triangles (ogre has 124k, the others are
under 21k), so the smaller of the two scans stands in. Where ../shared is absent (a clone of the project) the
default falls back to the built-in scene (clshade.default_scene()), and the output says so.
"""
from __future__ import annotations

import argparse
import csv
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

import numpy as np

import clshade
from clshade.device import ComputeDevice
from clshade.device_choice import choose_device
from clshade.scenefile import parse_size
from clshade.timing import machine_description, warm_up
from devices import make_scene

HERE = Path(__file__).resolve()
PEER = HERE.parent / "gl_peer.py"
DEFAULT_MESH = HERE.parent.parent.parent / "shared" / "meshes" / "nefertiti.obj"
DEFAULT_UP_AXIS = "z"   # nefertiti's
PEER_TIMEOUT_S = 1800


def build_scene(mesh: Optional[str], size: str, up_axis: Optional[str]) -> tuple[clshade.Scene, str, str, str]:
    """The scene, how the peer is to build the same one (its scene argument and up axis), and a line saying what
    it is."""
    if mesh is None:
        if DEFAULT_MESH.exists():
            up_axis = up_axis or DEFAULT_UP_AXIS
            return (make_scene(str(DEFAULT_MESH), size, up_axis), str(DEFAULT_MESH), up_axis,
                    f"{DEFAULT_MESH} (up axis {up_axis})")
        scene = clshade.default_scene().with_options(size=parse_size(size))
        return scene, "builtin", "y", f"built-in scene (clshade.default_scene()): {DEFAULT_MESH} is absent"
    if mesh == "builtin":
        return clshade.default_scene().with_options(size=parse_size(size)), "builtin", "y", "built-in scene"
    path = Path(mesh).resolve()
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    up_axis = up_axis or "y"
    what = f"{path}" if path.suffix == ".toml" else f"{path} (up axis {up_axis})"
    return make_scene(str(path), size, up_axis), str(path), up_axis, what


def save_cameras(cameras: list[clshade.Camera], path: Path) -> None:
    """The views for the peer: eye, target and up, (N, 3) each."""
    np.savez(path, **{name: np.array([getattr(c, name) for c in cameras], dtype=np.float64)
                      for name in ("eye", "target", "up")})


def run_peer(scene_arg: str, up_axis: str, size: str, methods: list[str], cameras: Path, keep: tuple[int, ...],
             out: Path) -> dict:
    command = [sys.executable, str(PEER), scene_arg, "--up-axis", up_axis, "--size", size, "--methods",
               ",".join(methods), "--cameras", str(cameras), "--keep", ",".join(map(str, keep)), "--out", str(out)]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=PEER_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return {"unavailable": f"the peer process ran past {PEER_TIMEOUT_S} s"}
    if done.returncode != 0:
        return {"unavailable": f"the peer process failed: {done.stderr.strip().splitlines()[-1:]}"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def time_render_many(renderer: clshade.Renderer, cameras: list[clshade.Camera], method: str
                     ) -> tuple[float, np.ndarray]:
    """(a): ms for all the views in one render_many call, and its (N, H, W, 3) images."""
    warm_up(lambda: renderer.render_many(cameras[:2], method=method, dtype=np.uint8))
    start = time.perf_counter()
    images = renderer.render_many(cameras, method=method, dtype=np.uint8)
    return (time.perf_counter() - start) * 1e3, images


def time_separate(renderer: clshade.Renderer, cameras: list[clshade.Camera], method: str, keep: tuple[int, ...]
                  ) -> tuple[float, dict[int, np.ndarray]]:
    """(b): ms for one update(camera=...) + render() per view, every image kept as render_many's are (a caller
    wants the views, and memory the allocator hands back warm would flatter (b)), and the images of the views
    `keep`."""
    own = renderer.scene.camera
    views = iter(range(len(cameras)))

    def one() -> None:
        renderer.update(camera=cameras[next(views, 0)])
        renderer.render(method=method, dtype=np.uint8)

    warm_up(one)
    images = []
    start = time.perf_counter()
    for camera in cameras:
        renderer.update(camera=camera)
        images.append(renderer.render(method=method, dtype=np.uint8))
    elapsed = (time.perf_counter() - start) * 1e3
    kept = {index: images[index] for index in keep}
    renderer.update(camera=own)
    return elapsed, kept


def stage_times(scene: clshade.Scene, cameras: list[clshade.Camera], methods: list[str], keep: tuple[int, ...],
                device: Optional[str]) -> dict[str, dict[int, dict[str, float]]]:
    """Per method and kept view, the device time per stage in ms (the median of 5 frames): a Renderer of its own
    on a profiling queue."""
    renderer = clshade.Renderer(scene, device=ComputeDevice(choose_device(device), profile=True))
    result: dict[str, dict[int, dict[str, float]]] = {}
    for method in methods:
        result[method] = {}
        for index in keep:
            renderer.update(camera=cameras[index])
            warm_up(lambda: renderer.render(method=method, dtype=np.uint8), 0.2)
            runs = []
            for _ in range(5):
                start = time.perf_counter()
                renderer.render(method=method, dtype=np.uint8)
                wall = (time.perf_counter() - start) * 1e3
                runs.append({**renderer.stage_times_ms(), "wall": wall})
            result[method][index] = {stage: statistics.median(run[stage] for run in runs) for stage in runs[0]}
    return result


def spread(values: list[float]) -> str:
    return f"{min(values):.2f}-{max(values):.2f}" if values else "—"


def measure(args: argparse.Namespace) -> dict:
    scene, scene_arg, up_axis, what = build_scene(args.mesh, args.size, args.up_axis)
    out = scene.output
    size = f"{out.width}x{out.height}"
    methods = args.methods.split(",")
    cameras = clshade.orbit(scene.camera, args.views)
    keep = tuple(sorted({0, args.views // 2}))
    renderer = clshade.Renderer(scene, device=args.device)
    peer_reason = None
    if scene.camera.world_to_camera is not None or scene.camera.projection != "perspective":
        peer_reason = "the peer draws perspective look-at cameras only"
    totals = {key: {m: [] for m in methods} for key in ("many", "separate", "peer")}
    peer_name = None
    many_images: dict[str, np.ndarray] = {}
    separate_images: dict[str, dict[int, np.ndarray]] = {}
    with tempfile.TemporaryDirectory() as folder:
        camera_file = Path(folder) / "cameras.npz"
        save_cameras(cameras, camera_file)
        for round_index in range(args.rounds):
            if peer_reason is None:
                print(f"views: round {round_index + 1}/{args.rounds}: llvmpipe ...", file=sys.stderr, flush=True)
                peer = run_peer(scene_arg, up_axis, size, methods, camera_file, keep, Path(folder))
                if "unavailable" in peer:
                    peer_reason = peer["unavailable"]
                    for m in methods:
                        totals["peer"][m].clear()
                else:
                    peer_name = peer["renderer"]
                    for m in methods:
                        totals["peer"][m].append(peer["totals"][m])
            print(f"views: round {round_index + 1}/{args.rounds}: clshade ...", file=sys.stderr, flush=True)
            for m in methods:
                order = ("many", "separate") if round_index % 2 == 0 else ("separate", "many")
                for mode in order:
                    if mode == "many":
                        elapsed, images = time_render_many(renderer, cameras, m)
                        many_images[m] = images[list(keep)]
                        del images
                    else:
                        elapsed, separate_images[m] = time_separate(renderer, cameras, m, keep)
                    totals[mode][m].append(elapsed)
        peer_images = {} if peer_reason else {
            m: {i: np.load(Path(folder) / f"{m}-{i}.npy") for i in keep} for m in methods}
    rows = []
    for m in methods:
        many, separate, theirs = totals["many"][m], totals["separate"][m], totals["peer"][m]
        row = {"method": m, "many_ms": statistics.median(many), "separate_ms": statistics.median(separate),
               "peer_ms": statistics.median(theirs) if theirs else None,
               "many_over_separate": statistics.median(many) / statistics.median(separate),
               "many_over_separate_rounds": [a / b for a, b in zip(many, separate)],
               "many_over_peer": statistics.median(many) / statistics.median(theirs) if theirs else None,
               "many_over_peer_rounds": [a / c for a, c in zip(many, theirs)],
               "same_bytes": all(np.array_equal(many_images[m][k], separate_images[m][i])
                                 for k, i in enumerate(keep))}
        for k, i in enumerate(keep):
            row[f"ssim_view{i}"] = clshade.compare(many_images[m][k], peer_images[m][i]).ssim if theirs else None
        rows.append(row)
    result = {"scene": what, "triangles": sum(len(mesh.faces) for mesh in scene.meshes), "lights": len(scene.lights),
              "size": size, "views": args.views, "rounds": args.rounds, "keep": keep,
              "machine": machine_description(renderer.device.info.label), "peer": peer_name,
              "peer_unavailable": peer_reason, "rows": rows}
    if args.stages:
        del renderer
        result["stages"] = stage_times(scene, cameras, methods, keep, args.device)
    return result


def report(result: dict, args: argparse.Namespace) -> None:
    n, keep = result["views"], result["keep"]
    print(f"scene:   {result['scene']}")
    print(f"         {result['triangles']} triangles, {result['lights']} lights, {result['size']}, "
          f"{n} views (clshade.orbit)")
    print(f"machine: {result['machine']}")
    if result["peer_unavailable"]:
        print(f"peer:    unavailable: {result['peer_unavailable']}; clshade's render_many against separate calls only")
    else:
        print(f"peer:    {result['peer']}, one GL context, the view's uniforms written per view, each view read back")
    print(f"medians of {result['rounds']} rounds' totals over the {n} views, readback included, the three taking "
          f"turns; (a) render_many, (b) {n} x update()+render(), (c) llvmpipe")
    ssim_heads = "".join(f" {'SSIM v' + str(i):>9}" for i in keep)
    print(f"{'method':>8} {'(a) ms':>8} {'(b) ms':>8} {'(c) ms':>8} {'a/c':>5} {'per round':>10} "
          f"{'a/b':>5} {'per round':>10}{ssim_heads} {'a==b':>5}")
    for row in result["rows"]:
        peer_ms = f"{row['peer_ms']:>8.0f}" if row["peer_ms"] is not None else f"{'—':>8}"
        a_c = f"{row['many_over_peer']:>5.2f}" if row["many_over_peer"] is not None else f"{'—':>5}"
        ssims = "".join(f" {row[f'ssim_view{i}']:>9.4f}" if row[f"ssim_view{i}"] is not None else f" {'—':>9}"
                        for i in keep)
        print(f"{row['method']:>8} {row['many_ms']:>8.0f} {row['separate_ms']:>8.0f} {peer_ms} {a_c} "
              f"{spread(row['many_over_peer_rounds']):>10} {row['many_over_separate']:>5.2f} "
              f"{spread(row['many_over_separate_rounds']):>10}{ssims} {'yes' if row['same_bytes'] else 'NO':>5}")
    print("per view (ms): " + ", ".join(
        f"{row['method']} (a) {row['many_ms'] / n:.1f} (b) {row['separate_ms'] / n:.1f}"
        + (f" (c) {row['peer_ms'] / n:.1f}" if row["peer_ms"] is not None else "") for row in result["rows"]))
    def verdict(row: dict) -> str:
        faster = "a<b yes" if row["many_over_separate"] < 1 else "a<b NO"
        if row["many_over_peer"] is None:
            return f"{row['method']} {faster}, a/c no peer"
        return f"{row['method']} {faster}, a/c<=0.5 {'yes' if row['many_over_peer'] <= 0.5 else 'NO'}"
    print("target, on the medians: " + "; ".join(verdict(row) for row in result["rows"]))
    if "stages" in result:
        stages = sorted({s for views in result["stages"].values() for t in views.values() for s in t} - {"wall"},
                        key=lambda s: ("transform", "light", "setup", "bin", "raster+shade", "readback").index(s)
                        if s in ("transform", "light", "setup", "bin", "raster+shade", "readback") else 99)
        print("device time per stage (ms, median of 5 frames, a profiling queue), and one render()'s wall time:")
        print(f"{'method':>8} {'view':>5} " + " ".join(f"{s:>12}" for s in stages) + f" {'sum':>7} {'wall':>7}")
        for method, views in result["stages"].items():
            for index, times in views.items():
                total = sum(times.get(s, 0.0) for s in stages)
                print(f"{method:>8} {index:>5} " + " ".join(f"{times.get(s, 0.0):>12.2f}" for s in stages)
                      + f" {total:>7.2f} {times['wall']:>7.2f}")
    if args.csv:
        with open(args.csv, "w", newline="") as handle:
            fields = ["method", "many_ms", "separate_ms", "peer_ms", "many_over_peer", "many_over_peer_min",
                      "many_over_peer_max", "many_over_separate", "many_over_separate_min", "many_over_separate_max",
                      *[f"ssim_view{i}" for i in keep], "same_bytes", "triangles", "size", "views", "rounds",
                      "scene", "machine", "peer"]
            writer = csv.DictWriter(handle, fields)
            writer.writeheader()
            for row in result["rows"]:
                writer.writerow({**{k: row[k] for k in fields if k in row},
                                 "many_over_peer_min": min(row["many_over_peer_rounds"], default=None),
                                 "many_over_peer_max": max(row["many_over_peer_rounds"], default=None),
                                 "many_over_separate_min": min(row["many_over_separate_rounds"]),
                                 "many_over_separate_max": max(row["many_over_separate_rounds"]),
                                 **{k: result[k] for k in ("triangles", "size", "views", "rounds", "scene",
                                                           "machine")},
                                 "peer": result["peer"] or f"unavailable: {result['peer_unavailable']}"})


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mesh", nargs="?", help="mesh or scene file, or 'builtin' (default: ../shared nefertiti)")
    parser.add_argument("--up-axis", choices=("y", "z"), help="the mesh's up axis (default: z for the default "
                                                              "mesh, y otherwise)")
    parser.add_argument("--size", default="640x480")
    parser.add_argument("--views", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=3, help="turns each takes (default 3)")
    parser.add_argument("--device")
    parser.add_argument("--methods", default="flat,gouraud,phong")
    parser.add_argument("--csv", type=Path, help="write the rows here too")
    parser.add_argument("--stages", action="store_true", help="add the device time per stage of the kept views")
    args = parser.parse_args()
    if args.views < 1 or args.rounds < 1:
        parser.error("--views and --rounds must be at least 1")
    try:
        result = measure(args)
    except FileNotFoundError as error:
        parser.error(str(error))
    report(result, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
