"""Speed against accuracy: every shading variant of each scene, timed and compared with the accurate image.

    python bench/tradeoff.py [SCENE.toml ...] [--out DIR] [--size 384x384] [--frames 10] [--device N]
                             [--scheduler ADDRESS]

Without SCENE it draws the built-in scenes (DEFAULT_SCENES): a uv-sphere with a sharp highlight between vertices
at three tessellations, a torus knot (Blinn-Phong) and a bumpy height field at a grazing angle. A variant is one
choice of method x precision (float64 where the device has cl_khr_fp64) x math x renormalize (Phong shading
only) x kernels; the model stays the scene's own. Per variant: the median ms of --frames frames of one reused
Renderer (8-bit readback included, after a warm-up frame that builds the kernels), and SSIM, PSNR and max abs
error of its float32 image against the float64 reference renderer (Phong shading, renormalized, the scene's
model); the spheres also against the exact sphere (bench/exact_sphere.py). Writes to DIR (default bench-out):
tradeoff.md (tables sorted by ms), tradeoff.csv, pareto.png and gouraud_vs_phong_<scene>.png.
"""
from __future__ import annotations

import argparse
import csv
import statistics
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Optional, Sequence

import matplotlib
import numpy as np
from skimage.metrics import structural_similarity

import clshade
from clshade.choose import candidates as variants, label   # the variants --min-ssim chooses from
from clshade.meshes import make_mesh
from clshade.procedural import bumpy_plane, torus_knot, uv_sphere
from clshade.reference import render_reference
from clshade.scene import METHODS, Camera, Light, Material, Output, Scene, Shading
from clshade.scenefile import parse_size
from clshade.timing import machine_description, median_frame_ms, warm_up
from exact_sphere import exact_sphere

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the file-only backend)

COLUMNS = ["scene", "method", "model", "precision", "math", "renormalize", "kernels",
           "ms", "ssim", "psnr", "max_abs", "ssim_exact"]
BASELINE = {"method": "phong", "precision": "float32", "math": "precise", "renormalize": True,
            "kernels": "specialized"}               # the accurate default path: the "x baseline" column
DPI = 72                                            # keeps each PNG well under 300 KB
COLOURS = {"flat": "tab:green", "gouraud": "tab:orange", "phong": "tab:blue"}


@dataclass(frozen=True)
class Case:
    name: str
    scene: Scene
    sphere: Optional[tuple[tuple[float, float, float], float]] = None   # (centre, radius) for the exact image


def _scene(mesh, eye, target, fov_y, lights, **shading) -> Scene:
    return Scene(Output(384, 384, (0.05, 0.05, 0.08)), Camera(eye, target, (0.0, 1.0, 0.0), fov_y, 0.1, 100.0),
                 (mesh,), tuple(lights), Shading(**shading))


def sphere_case(stacks: int, slices: int) -> Case:
    """Radius 1 at the origin. The point light mirrors the eye about the normal 7.03 degrees off a vertex in
    latitude and longitude: a cell centre of the 64 x 128 sphere, and 4.2 (16 x 32) or 7.0 (8 x 16) degrees
    from the nearest vertex of the coarser ones, so the sharp highlight peaks between vertices in all three."""
    eye = np.array([0.0, 0.0, 4.0])
    theta, phi = np.radians(90.0 - 7.03125), np.radians(270.0 + 7.03125)   # uv_sphere's angles; phi 270: +z
    n = np.array([np.sin(theta) * np.cos(phi), np.cos(theta), -np.sin(theta) * np.sin(phi)])
    v = (eye - n) / np.linalg.norm(eye - n)
    material = Material(ka=(0.1, 0.1, 0.1), kd=(0.7, 0.15, 0.1), ks=(0.8, 0.8, 0.8), shininess=200.0,
                        blinn_shininess=800.0)
    lights = [Light("ambient", color=(0.15, 0.15, 0.15)),
              Light("point", position=tuple(n + 5.0 * (2.0 * (n @ v) * n - v))),
              Light("directional", direction=(-1.0, 1.0, 0.5), diffuse=(0.3, 0.3, 0.4), specular=(0.3, 0.3, 0.4))]
    mesh = make_mesh("sphere", *uv_sphere(stacks, slices, 1.0), material=material)
    return Case(f"sphere-{stacks}x{slices}", _scene(mesh, tuple(eye), (0.0, 0.0, 0.0), 36.0, lights),
                ((0.0, 0.0, 0.0), 1.0))


def knot_case() -> Case:
    material = Material(kd=(0.2, 0.45, 0.8), ks=(0.7, 0.7, 0.7), shininess=40.0, blinn_shininess=160.0)
    lights = [Light("ambient", color=(0.1, 0.1, 0.1)),
              Light("point", position=(2.0, 3.0, 2.5), attenuation=(1.0, 0.05, 0.01)),
              Light("directional", direction=(-1.0, 0.8, 0.3), diffuse=(0.25, 0.3, 0.5), specular=(0.25, 0.3, 0.5))]
    mesh = make_mesh("knot", *torus_knot(), material=material)
    return Case("torus-knot", _scene(mesh, (0.0, 1.6, 2.2), (0.0, 0.0, 0.0), 40.0, lights, model="blinn-phong"))


def bumpy_case() -> Case:
    material = Material(kd=(0.6, 0.55, 0.4), ks=(0.6, 0.6, 0.6), shininess=60.0, blinn_shininess=240.0)
    lights = [Light("ambient", color=(0.1, 0.1, 0.1)),
              Light("point", position=(0.4, 0.8, -0.6), attenuation=(1.0, 0.0, 0.3))]
    mesh = make_mesh("bumpy", *bumpy_plane(frequency=36.0, amplitude=0.03), material=material)
    return Case("bumpy", _scene(mesh, (0.0, 0.6, 1.7), (0.0, 0.0, -0.4), 40.0, lights))


DEFAULT_SCENES = {"sphere-8x16": lambda: sphere_case(8, 16), "sphere-16x32": lambda: sphere_case(16, 32),
                  "sphere-64x128": lambda: sphere_case(64, 128), "torus-knot": knot_case, "bumpy": bumpy_case}


def load_case(name: str) -> Case:
    """A built-in scene by name, else a scene TOML file (no exact image)."""
    return DEFAULT_SCENES[name]() if name in DEFAULT_SCENES else Case(Path(name).stem, clshade.load_scene(name))


_renderers: dict[tuple[int, Optional[str]], tuple[Scene, clshade.Renderer]] = {}   # this process's (a worker's)


def _renderer(scene: Scene, device: Optional[str]) -> clshade.Renderer:
    """The process's Renderer of the scene, warmed up once; the scene held, so that its id stays its own."""
    if (id(scene), device) not in _renderers:
        renderer = clshade.Renderer(scene, device=device)
        warm_up(lambda: renderer.render(dtype=np.uint8))     # once per scene; then each variant's first frame
        _renderers.clear()
        _renderers[id(scene), device] = (scene, renderer)
    return _renderers[id(scene), device][1]


def has_fp64(scene: Scene, device: Optional[str]) -> bool:
    return _renderer(scene, device).device.info.has_fp64


def cell(scene: Scene, variant: dict, frames: int, device: Optional[str]) -> tuple[float, np.ndarray, str]:
    """One (scene, variant) cell, where it runs (here, or a Dask worker: then its frames all on that worker): the
    median ms, the float32 image, the device's label."""
    renderer = _renderer(scene, device)
    ms = median_frame_ms(renderer, frames, warm_up_s=0.0, **variant)  # a frame to build the kernels, then the median
    return ms, renderer.render(dtype=np.float32, **variant), renderer.device.info.label


def measure(case: Case, frames: int, device: Optional[str], client=None) -> tuple[list[dict], dict, str]:
    """Rows (COLUMNS) for every variant, the images the Gouraud-vs-Phong figure shows, the device's label. With
    client (a dask.distributed Client), each cell is a task, timed on its worker."""
    reference = render_reference(case.scene, method="phong", renormalize=True)     # once: it is slow
    exact = exact_sphere(case.scene, *case.sphere) if case.sphere else None
    rows, images = [], {"reference": reference}
    if client is None:
        chosen = variants(has_fp64(case.scene, device))
        cells = [cell(case.scene, v, frames, device) for v in chosen]
    else:
        scene = client.scatter(case.scene, broadcast=True)   # the scene travels to each worker once
        chosen = variants(client.submit(has_fp64, scene, device, pure=False).result())
        cells = client.gather([client.submit(cell, scene, v, frames, device, pure=False) for v in chosen])
    device_label = cells[0][2]
    for v, (ms, image, _) in zip(chosen, cells):
        c = clshade.compare(image, reference)
        rows.append({"scene": case.name, "model": case.scene.shading.model, **v, "ms": ms, "ssim": c.ssim,
                     "psnr": c.psnr, "max_abs": c.max_abs,
                     "ssim_exact": None if exact is None else clshade.compare(image, exact).ssim})
        if {**BASELINE, "method": v["method"]} == v:
            images[v["method"]] = image
    return rows, images, device_label


def pareto(points: Sequence[tuple[float, float]]) -> list[int]:
    """Indices of the non-dominated (time, error) points, fastest first (each more accurate than the last)."""
    front, best = [], np.inf
    for k in sorted(range(len(points)), key=lambda k: points[k]):
        if points[k][1] < best:
            front, best = front + [k], points[k][1]
    return front


def _fmt(value, digits: int) -> str:
    return "" if value is None else f"{value:.{digits}f}"


def write_csv(rows: list[dict], path: Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows({**r, "ms": _fmt(r["ms"], 3), "ssim": _fmt(r["ssim"], 7), "psnr": _fmt(r["psnr"], 2),
                          "max_abs": _fmt(r["max_abs"], 6), "ssim_exact": _fmt(r["ssim_exact"], 7)} for r in rows)


CHANGES = [("baseline", {}), ("fast math", {"math": "fast"}), ("float64", {"precision": "float64"}),
           ("no renormalize", {"renormalize": False}), ("generic kernels", {"kernels": "generic"}),
           ("Gouraud", {"method": "gouraud"}), ("flat", {"method": "flat"})]   # one option off the baseline


PAIRS = [("fast / precise math", "math", "fast", "precise", METHODS),
         ("float64 / float32", "precision", "float64", "float32", METHODS),
         ("no renormalize / renormalize (Phong shading)", "renormalize", False, True, ("phong",)),
         ("generic / specialized kernels (Phong shading)", "kernels", "generic", "specialized", ("phong",)),
         ("generic / specialized kernels (flat, Gouraud)", "kernels", "generic", "specialized", ("flat", "gouraud"))]


def _ratios(rows: list[dict], key: str, a, b, methods: Sequence[str]) -> list[float]:
    """ms(key = a) / ms(key = b) over every pair of rows that differ only in `key` (same scene too)."""
    same = [k for k in ("scene", *BASELINE) if k != key]
    ms_b = {tuple(r[k] for k in same): r["ms"] for r in rows if r[key] == b}
    return [r["ms"] / ms_b[tuple(r[k] for k in same)] for r in rows
            if r[key] == a and r["method"] in methods and tuple(r[k] for k in same) in ms_b]


def _row(rows: list[dict], **options) -> Optional[dict]:
    return next((r for r in rows if all(r[k] == x for k, x in options.items())), None)


def _cells(r: dict, base: Optional[dict]) -> str:
    return (f"| {r['ms']:.2f} | {_fmt(base and r['ms'] / base['ms'], 2)} | {r['ssim']:.6f} | {r['psnr']:.2f} "
            f"| {r['max_abs']:.4f} | {_fmt(r['ssim_exact'], 6) or 'n/a'} |")


def write_markdown(rows: list[dict], cases: list[Case], path: Path, header: str) -> None:
    head, rule = "| ms | x baseline | SSIM | PSNR dB | max abs | SSIM vs exact |", " ---: |" * 6
    lines = ["# Speed against accuracy of the shading variants", "", header, "", "![Pareto plot](pareto.png)", "",
             "## One change from the baseline", "", "| scene | change " + head, "| --- | --- |" + rule]
    by_scene = {case.name: [r for r in rows if r["scene"] == case.name] for case in cases}
    for name, mine in by_scene.items():
        base = _row(mine, **BASELINE)
        lines += [f"| {name} | {change} " + _cells(r, base) for change, options in CHANGES
                  if (r := _row(mine, **{**BASELINE, **options})) is not None]
    lines += ["", "## Time ratios of one option, all scenes", "",
              "Over every pair of variants that differ only in that option: robust to one noisy measurement.", "",
              "| ms ratio | median | min | max | pairs |", "| --- |" + " ---: |" * 4]
    for name, key, a, b, methods in PAIRS:
        if ratios := _ratios(rows, key, a, b, methods):
            lines.append(f"| {name} | {statistics.median(ratios):.2f} | {min(ratios):.2f} | {max(ratios):.2f} "
                         f"| {len(ratios)} |")
    for case in cases:
        mine = sorted(by_scene[case.name], key=lambda r: r["ms"])
        base = _row(mine, **BASELINE)
        lines += ["", f"## {case.name} ({sum(len(m.faces) for m in case.scene.meshes)} triangles, model "
                  f"{case.scene.shading.model})", "", "| variant " + head, "| --- |" + rule]
        lines += [f"| {f'**{label(r)}**' if r is base else label(r)} " + _cells(r, base) for r in mine]
        lines += ["", f"![Gouraud against Phong shading](gouraud_vs_phong_{case.name}.png)"]
    path.write_text("\n".join(lines) + "\n")


def _place_labels(ax, points, texts, size: float = 6.0) -> None:
    """Each label beside its point, moved up or down (with a leader line) until it overlaps no other label and
    stays inside the axes."""
    xy, frame = ax.transData.transform(points), ax.bbox
    char_w, line_h = 0.55 * size * DPI / 72, 1.25 * size * DPI / 72        # pixels
    boxes = []
    for k in sorted(range(len(points)), key=lambda k: tuple(xy[k])):
        (x, y), w = xy[k], len(texts[k]) * char_w
        dx = 4 if x + 4 + w < frame.x1 else -4 - w                          # left of the point at the right edge
        for dy in (s * step * line_h for step in range(40) for s in ((1,) if step == 0 else (1, -1))):
            box = (x + dx, y + dy - line_h / 2, x + dx + w, y + dy + line_h / 2)
            if frame.y0 <= box[1] and box[3] <= frame.y1 and not any(
                    b[0] < box[2] and box[0] < b[2] and b[1] < box[3] and box[1] < b[3] for b in boxes):
                break
        boxes.append(box)
        ax.annotate(texts[k], points[k], xytext=(dx, dy), textcoords="offset pixels", va="center", fontsize=size,
                    arrowprops=dict(arrowstyle="-", lw=0.3, color="0.5", shrinkA=0, shrinkB=2) if dy else None)


def plot_pareto(rows: list[dict], cases: list[Case], path: Path) -> None:
    """One panel per scene: ms against 1 - SSIM (log-log), every variant labelled, the frontier a step line."""
    fig, axes = plt.subplots(len(cases), 1, figsize=(11, 4.8 * len(cases)), dpi=DPI, squeeze=False)
    panels = []
    for ax, case in zip(axes[:, 0], cases):
        mine = [r for r in rows if r["scene"] == case.name]
        points = [(r["ms"], max(1.0 - r["ssim"], 1e-7)) for r in mine]     # clipped for the log scale
        ax.scatter(*zip(*points), c=[COLOURS[r["method"]] for r in mine], s=12, zorder=3)
        ax.step(*zip(*[points[k] for k in pareto(points)]), where="post", color="black", lw=0.8,
                label="Pareto frontier (fastest for each accuracy)")
        ax.set(xscale="log", yscale="log", title=f"{case.name} ({case.scene.shading.model} model)",
               xlabel="ms per frame (median)", ylabel="1 - SSIM against the reference (clipped at 1e-7)")
        ax.set_xlim(min(p[0] for p in points) / 1.1, max(p[0] for p in points) * 2.0)   # room for labels
        ax.set_ylim(5e-8, 10.0 * max(p[1] for p in points))                # room for labels
        ax.grid(True, which="major", lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
        panels.append((ax, points, [label(r) for r in mine]))
    fig.tight_layout()                  # before placing labels, which are placed in pixels
    for ax, points, texts in panels:
        _place_labels(ax, points, texts)
    fig.savefig(path, dpi=DPI, pil_kwargs={"optimize": True})
    plt.close(fig)


def plot_gouraud_vs_phong(case: Case, images: dict, path: Path) -> None:
    ref = images["reference"]
    ssim, ssim_map = structural_similarity(images["gouraud"].astype(np.float64), ref, data_range=1.0,
                                           channel_axis=-1, full=True)
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.3))
    titles = ("Gouraud (f32, precise)", "Phong (f32, precise)", "reference (float64, Phong)")
    for ax, title, image in zip(axes, titles, (images["gouraud"], images["phong"], ref)):
        ax.imshow(np.clip(image, 0.0, 1.0), interpolation="nearest")
        ax.set_title(title, fontsize=9)
    shown = axes[3].imshow(ssim_map.mean(axis=-1), cmap="magma", vmin=0.0, vmax=1.0, interpolation="nearest")
    axes[3].set_title(f"SSIM map, Gouraud vs reference (mean {ssim:.4f})", fontsize=9)
    fig.colorbar(shown, ax=axes[3], fraction=0.046)
    for ax in axes:
        ax.set_axis_off()
    fig.suptitle(case.name, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI, pil_kwargs={"optimize": True})
    plt.close(fig)


def run(scenes: Sequence[str], size: tuple[int, int], frames: int, out_dir: Path | str,
        device: Optional[str] = None, client=None) -> list[dict]:
    """Measures every variant of each scene (DEFAULT_SCENES names or TOML paths) and writes out_dir's files, the
    cells as tasks of `client` (a dask.distributed Client) where given. Returns the CSV's rows as dicts
    (ssim_exact None where no exact image applies)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start, cases, rows = time.perf_counter(), [], []
    for name in scenes:
        case = load_case(name)
        case = replace(case, scene=case.scene.with_options(size=size))
        case_rows, images, device_label = measure(case, frames, device, client)
        cases, rows = cases + [case], rows + case_rows
        plot_gouraud_vs_phong(case, images, out_dir / f"gouraud_vs_phong_{case.name}.png")
        print(f"{case.name}: {len(case_rows)} variants, {time.perf_counter() - start:.0f} s so far", flush=True)
    header = (f"Machine: {machine_description(device_label)}.  \n{size[0]}x{size[1]} pixels; ms: median of {frames} frames "
              f"per variant (one Renderer reused, 8-bit readback included, after a warm-up frame). SSIM, PSNR, max "
              f"abs: the float32 image against the float64 reference renderer (Phong shading, renormalized, the "
              f"scene's model); SSIM vs exact: against the ray-cast sphere. Bold: the baseline (the accurate "
              f"default path). Run time {time.perf_counter() - start:.0f} s.")
    write_csv(rows, out_dir / "tradeoff.csv")
    write_markdown(rows, cases, out_dir / "tradeoff.md", header)
    plot_pareto(rows, cases, out_dir / "pareto.png")
    return rows


def main(argv: Optional[Sequence[str]] = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", metavar="SCENE", help="scene TOML files (default: the built-in scenes)")
    parser.add_argument("--out", type=Path, default=Path("bench-out"))
    parser.add_argument("--size", default="384x384", help="WxH (default 384x384)")
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--device", help="an index or part of a name, as `clshade info` lists them")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler: each (scene, variant) cell is a "
                        "task, its frames timed on its worker (docs/distributed.md)")
    args = parser.parse_args(argv)
    try:
        size = parse_size(args.size)
    except clshade.SceneError as error:
        parser.error(str(error))
    client = None
    if args.scheduler:
        from clshade.batch import connect
        try:
            client = connect(args.scheduler)
        except clshade.UsageError as error:
            parser.error(str(error))
    try:
        run(args.scenes or list(DEFAULT_SCENES), size, args.frames, args.out, args.device, client)
    finally:
        if client is not None:
            client.close()
    print(f"wrote {args.out}/tradeoff.md, tradeoff.csv, pareto.png")


if __name__ == "__main__":
    main()
