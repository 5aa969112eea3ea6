"""A/B frame times of two revisions of clshade in one process, frames interleaved.

Issue 13 asks the median ratio of pairs to be at least 0.97 for flat, Gouraud and Phong at 640x480 and 1080p on a
scanned mesh.

    python bench/ab.py [--base REV] [--new REV|worktree] [--mesh ../shared/meshes/ogre.obj] [--up-axis y|z]
                       [--sizes 640x480,1920x1080] [--methods flat,gouraud,phong] [--pairs 15] [--device N]
                       [--out FILE.md]

Each revision's clshade/ and kernels/ are taken from git (`git archive REV`; --new worktree copies the working
tree's instead, the default; --base defaults to HEAD) into a temporary folder, where the package is renamed
clshade_base or clshade_new (its imports rewritten), so both import side by side and each builds its own kernel
sources; the working tree's package is never imported. Scenes: the built-in one and --mesh in bench/devices.py's
mesh scene (fitted, --up-axis z turned y-up), each built by each revision's own scenefile. For each scene, size
and method, one Renderer per revision on the same device (each its own ComputeDevice), both warmed up
(clshade.timing.warm_up), then --pairs pairs of one 8-bit frame (readback included) each, which revision goes
first alternating: ratio = base ms / new ms (above 1: new is faster). Reported: median ms of each, the median
ratio with its quartiles, and whether the two revisions' uint8 and float32 images are bit-identical.
"""
from __future__ import annotations

import argparse
import ast
import importlib
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from types import ModuleType
from typing import Callable, Optional

import numpy as np

HERE = Path(__file__).resolve()
REPO = HERE.parent.parent
DEFAULT_MESH = REPO.parent / "shared" / "meshes" / "ogre.obj"
METHOD_LABELS = {"flat": "flat", "gouraud": "Gouraud", "phong": "Phong"}
TARGET_RATIO = 0.97   # issue 13: new at most 3 % slower than base, per configuration
# the package's absolute imports (at the top and inside functions), and device.kernel_dir()'s package lookup
IMPORT = re.compile(r"^(\s*(?:from|import)\s+)clshade\b", re.MULTILINE)
PACKAGE_FILES = re.compile(r"""resources\.files\(["']clshade["']\)""")


def constants(file_name: str, *names: str) -> list:
    """Module-level constants of another bench script, read without importing it: its `import clshade` would
    load the working tree's package."""
    tree = ast.parse((HERE.parent / file_name).read_text())
    values = {target.id: node.value for node in tree.body if isinstance(node, ast.Assign)
              for target in node.targets if isinstance(target, ast.Name)}
    return [ast.literal_eval(values[name]) for name in names]


def git(*args: str) -> bytes:
    done = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True)
    if done.returncode:
        raise SystemExit(f"ab: git {' '.join(args)}: {done.stderr.decode().strip()}")
    return done.stdout


def describe(rev: str) -> str:
    if rev == "worktree":
        changed = git("status", "--porcelain", "--", "clshade", "kernels").decode().splitlines()
        return f"working tree (HEAD {short_hash('HEAD')}, {len(changed)} files changed in clshade/ and kernels/)"
    return f"{rev} ({short_hash(rev)})"


def short_hash(rev: str) -> str:
    return git("rev-parse", "--short", f"{rev}^{{commit}}").decode().strip()


def load_revision(rev: str, name: str, folder: Path) -> ModuleType:
    """clshade and its kernels at `rev` (or the working tree's), imported as the package `name`."""
    root = folder / name
    root.mkdir()
    if rev == "worktree":
        for part in ("clshade", "kernels"):
            shutil.copytree(REPO / part, root / part, ignore=shutil.ignore_patterns("__pycache__"))
    else:
        subprocess.run(["tar", "-x", "-C", str(root)], input=git("archive", rev, "clshade", "kernels"), check=True)
    (root / "clshade").rename(root / name)
    for path in (root / name).rglob("*.py"):
        text = IMPORT.sub(rf"\g<1>{name}", path.read_text())
        path.write_text(PACKAGE_FILES.sub(f'resources.files("{name}")', text))
    sys.path.insert(0, str(root))
    package = importlib.import_module(name)
    kernels = importlib.import_module(f"{name}.device").kernel_dir().resolve()
    if root not in kernels.parents:
        raise SystemExit(f"ab: {name} ({rev}) reads its kernels from {kernels}, not its own copy under {root}")
    print(f"ab: {name} = {describe(rev)}, kernels {kernels}", file=sys.stderr)
    return package


def device_index(package: ModuleType, name: Optional[str]) -> int:
    """The device --device or CLSHADE_DEVICE names, else the default rule's fallback (the newest PoCL's CPU
    device): choose_device() would probe several devices in a child running the working tree's package."""
    device = importlib.import_module(f"{package.__name__}.device")
    # the device rule lives in device_choice from the seam's revision on, in device before it
    try:
        rule = importlib.import_module(f"{package.__name__}.device_choice")
    except ModuleNotFoundError:
        rule = device
    name = name or os.environ.get(rule.DEVICE_ENV)
    if name:
        return rule.choose_device(name).index
    found = [info for info in device.list_devices() if not info.is_simulator]
    if not found:
        raise SystemExit("ab: no OpenCL device found")
    return max(found, key=lambda info: (info.is_cpu, info.pocl_version, -info.index)).index


def scenes(package: ModuleType, mesh: Optional[Path], up_axis: str) -> dict:
    """{label: Scene} of this revision's own Scene class: the built-in scene, and `mesh` in devices.py's scene."""
    out = {"built-in": package.default_scene()}
    if mesh is not None:
        scene_text, eye, z_up = constants("scaling.py", "SCENE") + constants("devices.py", "EYE", "Z_UP_TO_Y_UP")
        table = tomllib.loads(scene_text.format(width=640, height=480, eye=list(eye), mesh=mesh))
        table["mesh"][0]["fit"] = True
        if up_axis == "z":
            table["mesh"][0]["matrix"] = z_up
        scenefile = importlib.import_module(f"{package.__name__}.scenefile")
        out[mesh.stem] = scenefile.scene_from_table(table, mesh.with_suffix(".toml"))
    return out


def max_difference(renderers: list, method: str) -> float:
    """The largest difference between the two revisions' images, uint8 and float32 (0: bit-identical)."""
    worst = 0.0
    for dtype in (np.uint8, np.float32):
        base, new = (renderer.render(dtype=dtype, method=method) for renderer in renderers)
        if base.shape != new.shape:
            return float("inf")
        worst = max(worst, float(np.abs(base.astype(np.float64) - new).max()))
    return worst


def time_pairs(draws: list[Callable[[], object]], warm_ups: list[Callable], pairs: int) -> tuple[list, list]:
    """(base ms, new ms) of `pairs` pairs of frames, each revision warmed up first, the first of a pair alternating."""
    for warm_up, draw in zip(warm_ups, draws):
        warm_up(draw)
    times: tuple[list, list] = ([], [])
    for pair in range(pairs):
        for side in ((0, 1) if pair % 2 == 0 else (1, 0)):
            start = time.perf_counter()
            draws[side]()
            times[side].append((time.perf_counter() - start) * 1e3)
    return times


def run(args: argparse.Namespace, packages: list[ModuleType], index: int) -> list[str]:
    """The table's rows, one per scene, size and method."""
    devices = [importlib.import_module(f"{p.__name__}.device") for p in packages]
    computes = [device.ComputeDevice(device.list_devices()[index]) for device in devices]
    warm_ups = [importlib.import_module(f"{p.__name__}.timing").warm_up for p in packages]
    per_revision = [scenes(p, args.mesh, args.up_axis) for p in packages]
    rows = []
    for label in per_revision[0]:
        triangles = sum(len(mesh.faces) for mesh in per_revision[0][label].meshes)
        for width, height in args.sizes:
            renderers = [p.Renderer(s[label].with_options(size=(width, height)), device=compute)
                         for p, s, compute in zip(packages, per_revision, computes)]
            for method in args.methods:
                draws = [lambda r=r: r.render(dtype=np.uint8, method=method) for r in renderers]
                base, new = time_pairs(draws, warm_ups, args.pairs)
                ratios = [b / n for b, n in zip(base, new)]
                quartiles = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else ratios * 3
                difference = max_difference(renderers, method)
                identical = "yes" if difference == 0 else f"no (max abs {difference:.3g})"
                rows.append(f"| {label} ({triangles / 1000:.0f}k triangles) | {width}x{height} "
                            f"| {METHOD_LABELS.get(method, method)} | {statistics.median(base):.2f} "
                            f"| {statistics.median(new):.2f} | {statistics.median(ratios):.3f} "
                            f"({quartiles[0]:.3f}-{quartiles[2]:.3f}) | {identical} |")
                print(f"ab: {rows[-1]}", file=sys.stderr, flush=True)
    return rows


def parse_sizes(text: str) -> list[tuple[int, int]]:
    try:
        return [tuple(int(part) for part in size.lower().split("x", 1)) for size in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected sizes such as 640x480,1920x1080") from None


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", default="HEAD", help="git revision of the baseline (default HEAD)")
    parser.add_argument("--new", default="worktree", help="git revision, or `worktree` (the default)")
    parser.add_argument("--mesh", type=Path, default=DEFAULT_MESH, help=f"a mesh file (default {DEFAULT_MESH})")
    parser.add_argument("--no-mesh", action="store_true", help="the built-in scene only")
    parser.add_argument("--up-axis", choices=("y", "z"), default="y", help="the mesh file's up axis (default y)")
    parser.add_argument("--sizes", type=parse_sizes, default=parse_sizes("640x480,1920x1080"),
                        help="frame sizes, comma-separated (default 640x480,1920x1080)")
    parser.add_argument("--methods", type=lambda text: text.split(","), default=list(METHOD_LABELS),
                        help="shading methods, comma-separated (default flat,gouraud,phong)")
    parser.add_argument("--pairs", type=int, default=15, help="timed pairs of frames per row (default 15)")
    parser.add_argument("--device", help="OpenCL device index or name part (see `clshade info`)")
    parser.add_argument("--out", type=Path, help="also write the report here (markdown)")
    args = parser.parse_args()
    if args.pairs < 1:
        parser.error("--pairs must be at least 1")
    args.mesh = None if args.no_mesh else args.mesh.resolve()
    if args.mesh is not None and not args.mesh.is_file():
        parser.error(f"{args.mesh}: no such file")
    os.environ.pop("CLSHADE_KERNEL_DIR", None)   # it would point both revisions at one set of kernel sources

    start, load_start = time.perf_counter(), os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="clshade-ab-") as folder:
        packages = [load_revision(args.base, "clshade_base", Path(folder)),
                    load_revision(args.new, "clshade_new", Path(folder))]
        index = device_index(packages[0], args.device)
        label = importlib.import_module("clshade_base.device").list_devices()[index].label
        rows = run(args, packages, index)
        machine = importlib.import_module("clshade_base.timing").machine_description(label)
    leaked = sorted(name for name in sys.modules if name.split(".")[0] == "clshade")
    lines = [f"base: {describe(args.base)}; new: {describe(args.new)}; run {time.strftime('%Y-%m-%d %H:%M')}, "
             f"{(time.perf_counter() - start) / 60:.1f} min",
             f"machine: {machine}; load average {load_start:.2f} at the start, {os.getloadavg()[0]:.2f} at the end",
             "", f"Medians of {args.pairs} interleaved pairs of 8-bit frames (readback included), each revision "
             f"warmed up; ratio: base ms / new ms per pair (above 1: new is faster; issue 13 asks at least "
             f"{TARGET_RATIO}), median and quartiles; identical: uint8 and float32 images bit for bit.", "",
             "| scene | size | method | base ms | new ms | ratio (quartiles) | identical |",
             "| --- | --- | --- | ---: | ---: | ---: | --- |", *rows]
    if leaked:
        lines += ["", f"error: the working tree's package was imported ({', '.join(leaked)}): timings unreliable"]
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")
    return 1 if leaked else 0


if __name__ == "__main__":
    sys.exit(main())
