"""Speed against accuracy: every shading variant of each scene, timed and compared with the ideal image.

    python bench/tradeoff.py [SCENE.toml ...] [--out DIR] [--size 384x384 [--size 1920x1080]] [--rounds 15]
                             [--device N] [--scheduler ADDRESS]

Without SCENE it draws the built-in scenes (DEFAULT_SCENES): a uv-sphere with a sharp highlight between vertices
at three tessellations, a torus knot (Blinn-Phong) and a bumpy height field at a grazing angle. A variant is one
choice of method x precision (float64 where the device has cl_khr_fp64) x math x renormalize (Phong shading
only) x kernels, the model staying the scene's own; and the accurate path of each method at 4 and 16 samples,
supersampled and multisampled (anti_aliased()). Timing: --rounds rounds in which every variant takes a turn, an
untimed frame and then the median of TURN_FRAMES frames (8-bit readback included, each variant's kernels built
first), the order shuffled each round, the rounds in PASSES passes over the scenes (time_scenes), then extra rounds
of the baseline and the variants whose interval is still wider than +-5 % (time_scene); a variant's ms is the median
of its turns, and its "x baseline" the median of its per-round ratios to the baseline's turn of the same round, with
a 95 % bootstrap interval. Accuracy: SSIM, PSNR and max abs error of its float32 image against the ideal image, the
float64 reference renderer integrated over each pixel's area (IDEAL_GRID x IDEAL_GRID samples, Phong shading,
renormalized, the scene's model); the spheres also against the exact sphere integrated the same way
(bench/exact_sphere.py). Writes to DIR (default bench-out; DIR/WxH with several sizes): tradeoff.md (tables sorted
by ms), tradeoff.csv, pareto.png, gouraud_vs_phong_<scene>.png and silhouette_<scene>.png (a crop at 1, 4 and 16
samples beside the ideal image's).
"""
from __future__ import annotations

import argparse
import csv
import hashlib
import itertools
import statistics
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Optional, Sequence

import matplotlib
import numpy as np
from skimage.metrics import structural_similarity

import clshade
from clshade.caches import cache_home, scene_digest, source_hash
from clshade.choose import label
from clshade.meshes import make_mesh
from clshade.procedural import bumpy_plane, torus_knot, uv_sphere
from clshade.reference import IDEAL_GRID, render_ideal
from clshade.scene import KERNELS, MATHS, METHODS, PRECISIONS, Camera, Light, Material, Output, Scene, Shading
from clshade.scenefile import parse_size
from clshade.timing import TURN_FRAMES, machine_description, paired_ratio, settled_turn_ms, warm_up
import exact_sphere as exact_sphere_module
from exact_sphere import exact_sphere

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the file-only backend)

COLUMNS = ["scene", "method", "model", "precision", "math", "renormalize", "kernels", "samples", "sample_shading",
           "ms", "rounds", "x_baseline", "x_low", "x_high", "ssim", "psnr", "max_abs", "ssim_exact"]
BASELINE = {"method": "phong", "precision": "float32", "math": "precise", "renormalize": True,
            "kernels": "specialized", "samples": 1, "sample_shading": "sample"}   # the accurate default path
BOOTSTRAP = 2000                                    # resamples of the paired ratios' median, for its interval
HALF_WIDTH = 0.05                                   # extra rounds until each interval is within +-5 % of its ratio
MAX_EXTRA_ROUNDS = 45
PASSES = 3                                          # over the scenes, each a share of every scene's rounds
DPI = 72                                            # keeps each PNG well under 300 KB
EXACT_SOURCE = hashlib.sha256(Path(exact_sphere_module.__file__).read_bytes()).hexdigest()[:8]
IDEAL_DIR = "bench-ideal"                           # under clshade's cache folder (clshade.caches.cache_home)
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


def anti_aliased() -> list[dict]:
    """Each method's accurate path at 4 and 16 samples, supersampled and (but flat, the same) multisampled."""
    return [{**BASELINE, "method": method, "samples": samples, "sample_shading": shading}
            for method in METHODS for samples in (4, 16)
            for shading in (("sample",) if method == "flat" else ("sample", "pixel"))]


def bench_variants(fp64: bool) -> list[dict]:
    """Every variant at one sample (those --min-ssim chooses from, and the generic kernels), then the
    anti-aliased ones."""
    precisions = PRECISIONS if fp64 else ("float32",)
    return [{**BASELINE, "method": method, "precision": precision, "math": math, "renormalize": renormalize,
             "kernels": kernels} for method, precision, math, kernels in itertools.product(METHODS, precisions,
                                                                                          MATHS, KERNELS)
            for renormalize in ((True, False) if method == "phong" else (True,))] + anti_aliased()


def time_scene(scene: Scene, device: Optional[str], rounds: Sequence[int],
               earlier: Optional[np.ndarray] = None) -> tuple[list[dict], np.ndarray, str]:
    """Rounds of every variant (bench_variants) of one scene, where they run (here, or a Dask worker): (the variants;
    each one's frame ms in each of `rounds`, NaN in a round it did not draw; the device's label). A round gives every
    variant a turn (settled_turn_ms: a frame to settle, then the median of TURN_FRAMES), so that slow spells of a shared
    machine fall on all of them alike, in an order shuffled from round to round (the round's number its seed): a turn
    still depends a little on the one before it, which a fixed cycle would make a bias of the same variants in every
    round. Given `earlier` (the times of the rounds before), the rounds are extra ones: turns for the baseline and the
    variants whose paired ratio's interval is still wider than +-HALF_WIDTH (the cheapest frames, whose noise is the
    largest part of them), until none is left."""
    renderer = clshade.Renderer(scene, device=device)
    chosen = bench_variants(renderer.device.info.has_fp64)
    base = chosen.index(BASELINE)
    times = np.full((len(chosen), len(rounds)), np.nan)
    drawing = list(range(len(chosen)))

    def still_wide(so_far: np.ndarray) -> list[int]:
        return [k for k in drawing if k == base or _wide(so_far[k], so_far[base])]

    if earlier is not None:      # only what the extra rounds will draw is built
        drawing = still_wide(earlier)
    warm_up(lambda: renderer.render(dtype=np.uint8))
    for k in drawing:                                   # each variant's kernels built before any round
        renderer.render(dtype=np.uint8, **chosen[k])
    for column, seed in enumerate(rounds):
        if earlier is not None:
            if column:
                drawing = still_wide(np.concatenate([earlier, times[:, :column]], axis=1))
            if drawing == [base]:
                times = times[:, :column]
                break
        for k in np.random.default_rng(seed).permutation(drawing):
            times[k, column] = settled_turn_ms(lambda: renderer.render(dtype=np.uint8, **chosen[k]))
    return chosen, times, renderer.device.info.label


def draw_variants(scene: Scene, device: Optional[str]) -> tuple[list[dict], list[np.ndarray]]:
    """The variants (bench_variants, for the device) and each one's float32 image, where it runs."""
    renderer = clshade.Renderer(scene, device=device)
    chosen = bench_variants(renderer.device.info.has_fp64)
    return chosen, [renderer.render(dtype=np.float32, **v) for v in chosen]


def time_scenes(cases: Sequence[Case], rounds: int, device: Optional[str], client=None,
                progress: Callable[[str], None] = print) -> list[tuple[list[dict], np.ndarray, str]]:
    """Each case's variants, times (variants x rounds) and device label, as time_scene gives them. The `rounds`
    rounds of each scene come in PASSES passes over the scenes, so that a slow spell of the machine (minutes long)
    falls on some of every scene's rounds rather than on all of one scene's, where it would move that scene's
    ratios (a slow spell does not slow every variant alike); then each scene's extra rounds. With client (a
    dask.distributed Client), each scene's pass is a task, one at a time (scenes timed side by side would share
    the cores), on whichever worker Dask gives it: each round's ratios are one worker's."""
    passes = np.array_split(np.arange(rounds), min(PASSES, rounds))
    chosen: list[Optional[list[dict]]] = [None] * len(cases)
    times: list[list[np.ndarray]] = [[] for _ in cases]                 # each case's passes, in order
    device_labels = [""] * len(cases)

    def take(k: int, result: tuple[list[dict], np.ndarray, str]) -> None:
        variants, drawn, device_labels[k] = result
        if chosen[k] is not None:
            _same_variants(cases[k], chosen[k], variants, "its passes")
        chosen[k] = variants
        times[k].append(drawn)

    for number, seeds in enumerate(passes, 1):
        for k, case in enumerate(cases):
            take(k, _on(client, time_scene, case.scene, device, seeds.tolist()))
        progress(f"pass {number} of {len(passes)}: {len(seeds)} rounds of each of {len(cases)} scenes")
    extra = list(range(rounds, rounds + MAX_EXTRA_ROUNDS))
    for k, case in enumerate(cases):
        take(k, _on(client, time_scene, case.scene, device, extra, np.concatenate(times[k], axis=1)))
    return [(variants, np.concatenate(mine, axis=1), device_label)
            for variants, mine, device_label in zip(chosen, times, device_labels)]


def _same_variants(case: Case, mine: list[dict], other: list[dict], what: str) -> None:
    """Refuses results of one scene from devices with different variants (float64 on one, not on another)."""
    if other != mine:
        raise RuntimeError(f"{case.name}: {what} ran on devices with different variants (float64 on one, not on "
                           f"another): use workers with the same device")


def _on(client, function: Callable, *args):
    """function(*args) here, or as a task of client (a dask.distributed Client), waited for."""
    if client is None:
        return function(*args)
    return client.submit(function, *args, pure=False).result()


def _wide(times: np.ndarray, base: np.ndarray) -> bool:
    """Whether the paired ratio's 95 % interval over the rounds drawn is wider than +-HALF_WIDTH of it."""
    drawn = ~np.isnan(times)
    x, low, high = paired_ratio(times[drawn], base[drawn], BOOTSTRAP)
    return high - low > 2 * HALF_WIDTH * x


def kept(kind: str, scene: Scene, compute: Callable[[], np.ndarray]) -> np.ndarray:
    """An accurate image, computed once per scene (it takes minutes at 1920x1080) and kept in clshade's cache
    folder (IDEAL_DIR), keyed on the scene, IDEAL_GRID and the sources of the reference and of exact_sphere.py."""
    sources = source_hash(Path(clshade.reference.__file__).parent, (".py",)) + EXACT_SOURCE
    path = cache_home() / IDEAL_DIR / f"{kind}-{scene_digest(scene)}-{IDEAL_GRID}-{sources}.npy"
    try:
        return np.load(path)
    except (OSError, ValueError):
        image = compute()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        np.save(path.with_suffix(".part.npy"), image)
        path.with_suffix(".part.npy").replace(path)
    except OSError:
        pass   # not kept: computed again next time
    return image


def accuracy_rows(case: Case, chosen: list[dict], times: np.ndarray,
                  images_of: list[np.ndarray]) -> tuple[list[dict], dict]:
    """Rows (COLUMNS) for every variant of one scene, from its times (time_scenes) and its variants and images
    (draw_variants), and the images the scene's figures show."""
    ideal = kept("ideal", case.scene, lambda: render_ideal(case.scene, method="phong", renormalize=True))
    exact = kept("exact", case.scene, lambda: exact_sphere(case.scene, *case.sphere, grid=IDEAL_GRID)) \
        if case.sphere else None
    rows, images = [], {"reference": ideal}
    base = times[chosen.index(BASELINE)]
    for v, ms, image in zip(chosen, times, images_of):
        c = clshade.compare(image, ideal)
        drawn = ~np.isnan(ms)
        x, low, high = paired_ratio(ms[drawn], base[drawn], BOOTSTRAP)
        rows.append({"scene": case.name, "model": case.scene.shading.model, **v, "ms": float(np.median(ms[drawn])),
                     "rounds": int(drawn.sum()),
                     "x_baseline": x, "x_low": low, "x_high": high, "ssim": c.ssim, "psnr": c.psnr,
                     "max_abs": c.max_abs, "ssim_exact": None if exact is None else clshade.compare(image, exact).ssim})
        if {**BASELINE, "method": v["method"]} == v:
            images[v["method"]] = image
        if {**BASELINE, "samples": v["samples"]} == v:
            images[f"x{v['samples']}"] = image
    return rows, images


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
        writer.writerows({**r, "ms": _fmt(r["ms"], 3), "x_baseline": _fmt(r["x_baseline"], 3),
                          "x_low": _fmt(r["x_low"], 3), "x_high": _fmt(r["x_high"], 3), "ssim": _fmt(r["ssim"], 7),
                          "psnr": _fmt(r["psnr"], 2), "max_abs": _fmt(r["max_abs"], 6),
                          "ssim_exact": _fmt(r["ssim_exact"], 7)} for r in rows)


CHANGES = [("baseline", {}), ("fast math", {"math": "fast"}), ("float64", {"precision": "float64"}),
           ("no renormalize", {"renormalize": False}), ("generic kernels", {"kernels": "generic"}),
           ("Gouraud", {"method": "gouraud"}), ("flat", {"method": "flat"}),
           ("4 samples", {"samples": 4}), ("4 samples, multisampled", {"samples": 4, "sample_shading": "pixel"}),
           ("16 samples", {"samples": 16}),
           ("16 samples, multisampled", {"samples": 16, "sample_shading": "pixel"})]   # one option off the baseline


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


def _cells(r: dict) -> str:
    return (f"| {r['ms']:.2f} | {r['rounds']} | {r['x_baseline']:.2f} | {r['x_low']:.2f}-{r['x_high']:.2f} "
            f"| {r['ssim']:.6f} | {r['psnr']:.2f} | {r['max_abs']:.4f} | {_fmt(r['ssim_exact'], 6) or 'n/a'} |")


def write_markdown(rows: list[dict], cases: list[Case], path: Path, header: str) -> None:
    head = "| ms | rounds | x baseline | 95 % interval | SSIM | PSNR dB | max abs | SSIM vs exact |"
    rule = " ---: |" * 8
    lines = ["# Speed against accuracy of the shading variants", "", header, "", "![Pareto plot](pareto.png)", "",
             "## One change from the baseline", "", "| scene | change " + head, "| --- | --- |" + rule]
    by_scene = {case.name: [r for r in rows if r["scene"] == case.name] for case in cases}
    for name, mine in by_scene.items():
        lines += [f"| {name} | {change} " + _cells(r) for change, options in CHANGES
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
        lines += [f"| {f'**{label(r)}**' if r is base else label(r)} " + _cells(r) for r in mine]
        lines += ["", f"![Gouraud against Phong shading](gouraud_vs_phong_{case.name}.png)",
                  "", f"![A silhouette at 1, 4 and 16 samples and in the ideal image](silhouette_{case.name}.png)"]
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


MARKERS = {1: "o", 4: "^", 16: "s"}                  # by samples per pixel


def plot_pareto(rows: list[dict], cases: list[Case], path: Path) -> None:
    """One panel per scene: ms against 1 - SSIM (log-log), coloured by method, shaped by samples; the frontier a
    step line, and only its variants and the baseline labelled, so that the labels stay readable."""
    fig, axes = plt.subplots(len(cases), 1, figsize=(11, 4.8 * len(cases)), dpi=DPI, squeeze=False)
    panels = []
    for ax, case in zip(axes[:, 0], cases):
        mine = [r for r in rows if r["scene"] == case.name]
        points = [(r["ms"], max(1.0 - r["ssim"], 1e-7)) for r in mine]     # clipped for the log scale
        for samples, marker in MARKERS.items():
            shown = [k for k, r in enumerate(mine) if r["samples"] == samples]
            ax.scatter([points[k][0] for k in shown], [points[k][1] for k in shown], marker=marker, s=14,
                       c=[COLOURS[mine[k]["method"]] for k in shown], zorder=3,
                       label=f"{samples} sample{'s' if samples > 1 else ''} per pixel")
        front = pareto(points)
        ax.step(*zip(*[points[k] for k in front]), where="post", color="black", lw=0.8,
                label="Pareto frontier (fastest for each accuracy)")
        ax.set(xscale="log", yscale="log", title=f"{case.name} ({case.scene.shading.model} model; colour: "
               f"flat green, Gouraud orange, Phong blue)", xlabel="ms per frame (median of the rounds)",
               ylabel="1 - SSIM against the ideal image (clipped at 1e-7)")
        ax.set_xlim(min(p[0] for p in points) / 1.1, max(p[0] for p in points) * 2.0)   # room for labels
        ax.set_ylim(5e-8, 10.0 * max(p[1] for p in points))                # room for labels
        ax.grid(True, which="major", lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
        named = sorted(set(front) | {k for k, r in enumerate(mine) if all(r[key] == x for key, x in BASELINE.items())})
        panels.append((ax, [points[k] for k in named], [label(mine[k]) for k in named]))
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
    titles = ("Gouraud (f32, precise)", "Phong (f32, precise)", "ideal image (float64, Phong, area-integrated)")
    for ax, title, image in zip(axes, titles, (images["gouraud"], images["phong"], ref)):
        ax.imshow(np.clip(image, 0.0, 1.0), interpolation="nearest")
        ax.set_title(title, fontsize=9)
    shown = axes[3].imshow(ssim_map.mean(axis=-1), cmap="magma", vmin=0.0, vmax=1.0, interpolation="nearest")
    axes[3].set_title(f"SSIM map, Gouraud vs the ideal image (mean {ssim:.4f})", fontsize=9)
    fig.colorbar(shown, ax=axes[3], fraction=0.046)
    for ax in axes:
        ax.set_axis_off()
    fig.suptitle(case.name, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI, pil_kwargs={"optimize": True})
    plt.close(fig)


CROP = 24   # px: the silhouette crops' side


def plot_silhouette(case: Case, images: dict, path: Path) -> None:
    """The accurate path at 1, 4 and 16 samples and the ideal image, cropped where anti-aliasing changes the
    most along slanted edges (where the stair-steps show), each pixel drawn as a block."""
    gy, gx = np.gradient(images["reference"].sum(axis=-1))
    slant = 2.0 * np.abs(gx * gy) / (gx * gx + gy * gy + 1e-12)     # 1 on a 45-degree edge, 0 on an axis
    change = np.abs(images["x16"] - images["x1"]).sum(axis=-1) * slant
    table = np.pad(change.cumsum(0).cumsum(1), ((1, 0), (1, 0)))    # each CROP x CROP window's sum
    sums = table[CROP:, CROP:] - table[:-CROP, CROP:] - table[CROP:, :-CROP] + table[:-CROP, :-CROP]
    y0, x0 = np.unravel_index(np.argmax(sums), sums.shape)
    fig, axes = plt.subplots(1, 4, figsize=(12, 3.4))
    for ax, (key, title) in zip(axes, (("x1", "1 sample"), ("x4", "4 samples"), ("x16", "16 samples"),
                                       ("reference", f"ideal ({IDEAL_GRID} x {IDEAL_GRID} samples, float64)"))):
        crop = np.clip(images[key][y0:y0 + CROP, x0:x0 + CROP], 0.0, 1.0)
        ssim = "" if key == "reference" else f", SSIM {clshade.compare(images[key], images['reference']).ssim:.5f}"
        ax.imshow(crop, interpolation="nearest")
        ax.set_title(title + ssim, fontsize=9)
        ax.set_axis_off()
    fig.suptitle(f"{case.name}: pixels ({x0}, {y0}) to ({x0 + CROP - 1}, {y0 + CROP - 1}), Phong shading, f32",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=DPI, pil_kwargs={"optimize": True})
    plt.close(fig)


def run(scenes: Sequence[str], size: tuple[int, int], rounds: int, out_dir: Path | str,
        device: Optional[str] = None, client=None) -> list[dict]:
    """Measures every variant of each scene (DEFAULT_SCENES names or TOML paths) and writes out_dir's files, each
    scene's pass of rounds a task of `client` (a dask.distributed Client) where given. Returns the CSV's rows as dicts
    (ssim_exact None where no exact image applies)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    cases = [load_case(name) for name in scenes]
    cases = [replace(case, scene=case.scene.with_options(size=size)) for case in cases]
    timed = time_scenes(cases, rounds, device, client,
                        lambda news: print(f"{news}, {time.perf_counter() - start:.0f} s so far", flush=True))
    rows = []
    for case, (chosen, times, device_label) in zip(cases, timed):
        drawn, images_of = _on(client, draw_variants, case.scene, device)   # a scene at a time: 1 GB at 1080p
        _same_variants(case, chosen, drawn, "its images and its timings")
        case_rows, images = accuracy_rows(case, chosen, times, images_of)
        rows += case_rows
        plot_gouraud_vs_phong(case, images, out_dir / f"gouraud_vs_phong_{case.name}.png")
        plot_silhouette(case, images, out_dir / f"silhouette_{case.name}.png")
    header = (f"Machine: {machine_description(device_label)}.  \n{size[0]}x{size[1]} pixels; {rounds} rounds, each "
              f"giving every variant a turn in a shuffled order, an untimed frame and then the median of "
              f"{TURN_FRAMES} frames (8-bit readback included, kernels built first), in {min(PASSES, rounds)} passes "
              f"over the scenes (a Renderer each), then up to {MAX_EXTRA_ROUNDS} more of the baseline and the "
              f"variants whose interval is wider than +-{HALF_WIDTH:.0%} (rounds: a variant's count); ms: a "
              f"variant's median; x baseline: "
              f"the median of its per-round ratios to the baseline's frame, with a 95 % bootstrap interval. SSIM, "
              f"PSNR, max abs: the float32 image against the ideal image (the float64 reference integrated over "
              f"each pixel, {IDEAL_GRID} x {IDEAL_GRID} samples, Phong shading, renormalized, the scene's model); "
              f"SSIM vs exact: against the ray-cast sphere integrated the same way. Bold: the baseline (the "
              f"accurate default path, one sample). Run "
              f"time {time.perf_counter() - start:.0f} s.")
    write_csv(rows, out_dir / "tradeoff.csv")
    write_markdown(rows, cases, out_dir / "tradeoff.md", header)
    plot_pareto(rows, cases, out_dir / "pareto.png")
    return rows


def main(argv: Optional[Sequence[str]] = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenes", nargs="*", metavar="SCENE", help="scene TOML files (default: the built-in scenes)")
    parser.add_argument("--out", type=Path, default=Path("bench-out"))
    parser.add_argument("--size", action="append", help="WxH (default 384x384); given again, each size is "
                        "measured in turn and written to OUT/WxH")
    parser.add_argument("--rounds", type=int, default=15, help="frames per variant, one a round (default 15)")
    parser.add_argument("--device", help="an index or part of a name, as `clshade info` lists them")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler: each scene's pass of rounds is a "
                        "task, timed on its worker (docs/distributed.md)")
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds: must be at least 1, got {args.rounds}")
    try:
        sizes = [parse_size(size) for size in args.size or ["384x384"]]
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
        for size in sizes:
            out = args.out / f"{size[0]}x{size[1]}" if len(sizes) > 1 else args.out
            run(args.scenes or list(DEFAULT_SCENES), size, args.rounds, out, args.device, client)
            print(f"wrote {out}/tradeoff.md, tradeoff.csv, pareto.png")
    finally:
        if client is not None:
            client.close()


if __name__ == "__main__":
    main()
