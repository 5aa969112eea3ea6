"""The `clshade` command: render, compare, info, batch, warm. User mistakes print one line on stderr and exit 2."""
from __future__ import annotations

import argparse
import logging
import sys
import time
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import NoReturn, Optional, Sequence

import numpy as np

from clshade.errors import ClshadeError, UsageError
from clshade.outputs import OUTPUTS, validate_outputs
from clshade.scene import CULLS, KERNELS, MATHS, METHODS, MODELS, PRECISIONS, SAMPLE_COUNTS, SAMPLE_SHADINGS

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:   # one line instead of usage + message
        self.exit(EXIT_USAGE, f"{self.prog}: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="clshade", description="Render shaded triangle meshes with OpenCL kernels.")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    render = commands.add_parser("render", help="render a scene file (or the built-in scene) to PNG / .npy, "
                                 "its per-pixel outputs to .npz / a sheet")
    render.add_argument("scene", nargs="?", type=Path, help="scene TOML file; omitted: the built-in scene")
    render.add_argument("-o", "--output", type=Path, help="PNG to write")
    render.add_argument("--npy", type=Path, help="also (or instead) write the float32 image as .npy")
    render.add_argument("--outputs", type=_output_names, metavar="NAMES",
                        help=f"per-pixel outputs to write to --npz and/or --sheet, a comma list of "
                             f"{', '.join(OUTPUTS)} (docs/scene-format.md, Outputs)")
    render.add_argument("--npz", type=Path,
                        help="write the --outputs as a compressed .npz, one array per name in its contract dtype; "
                             "plus `color` (float32 linear RGB in [0, 1], as --npy) when -o or --npy renders it")
    render.add_argument("--sheet", type=Path, metavar="PNG",
                        help="write one labelled picture of the --outputs (plus the colour when -o or --npy "
                             "renders it), to look at. --npz and --sheet need --outputs: for the colour alone "
                             "give --outputs color")
    _add_shading_options(render)
    render.add_argument("--min-ssim", type=float, metavar="S",
                        help="choose the fastest variant whose SSIM against the ideal image meets S on this scene "
                             "(instead of --method/--precision/--math/--renormalize/--kernels/--samples/"
                             "--sample-shading); what it measures is kept per scene, size and device, so the same "
                             "call again decides at once")
    render.add_argument("--no-choice-cache", action="store_true",
                        help="with --min-ssim: measure afresh, neither using nor keeping earlier measurements")

    compare = commands.add_parser("compare", help="SSIM, PSNR and max abs error of two images (PNG or .npy)")
    compare.add_argument("a", type=Path)
    compare.add_argument("b", type=Path)

    info = commands.add_parser("info", help="OpenCL platforms and devices, and the one chosen")
    info.add_argument("--device", help="show which device this name selects")
    info.add_argument("--probe", action="store_true", help="measure every device's probe frame again")

    batch = commands.add_parser("batch", help="render many views of a scene into a folder, resumable, on this "
                                "machine or a Dask cluster (docs/distributed.md)")
    batch.add_argument("scene", nargs="?", type=Path, help="scene TOML file; omitted: the built-in scene")
    batch.add_argument("--out", type=Path, required=True, metavar="DIR",
                       help="where view_NNNNN.png (and .npz) and manifest.jsonl go")
    views = batch.add_mutually_exclusive_group(required=True)
    views.add_argument("--orbit", type=int, metavar="N", help="N views about the scene camera's target (view 0: "
                       "the scene's own camera)")
    views.add_argument("--views", type=Path, metavar="VIEWS.json", help="a JSON list of camera tables")
    batch.add_argument("--outputs", type=_output_names, metavar="NAMES",
                       help="per-pixel outputs to write to each view's .npz, a comma list")
    _add_shading_options(batch)
    batch.add_argument("--shard", metavar="I/N", help="only the views whose index is I modulo N (job arrays)")
    cluster = batch.add_mutually_exclusive_group()
    cluster.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler's address: the views go to its "
                         "workers as tasks")
    cluster.add_argument("--workers", type=int, metavar="N", help="a Dask LocalCluster of N worker processes here")
    batch.add_argument("--quiet", action="store_true", help="no progress bar")

    warm = commands.add_parser("warm", help="build the kernels of every method and model of these scenes (or the "
                               "built-in scene) ahead of time, into the OpenCL runtimes' caches (for CI images)")
    warm.add_argument("scenes", nargs="*", type=Path, metavar="SCENE", help="scene TOML files")
    warm.add_argument("--size", metavar="WxH", help="replace the scenes' output size (their kernels are the same at "
                      "every size)")
    warm.add_argument("--device", help="OpenCL device index or name part, or `all` (every device but simulators)")
    return parser


def _add_shading_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--method", choices=METHODS)
    parser.add_argument("--model", choices=MODELS)
    parser.add_argument("--size", metavar="WxH", help="replace the output size, e.g. 1920x1080")
    parser.add_argument("--cull", choices=CULLS)
    parser.add_argument("--precision", choices=PRECISIONS)
    parser.add_argument("--math", choices=MATHS)
    parser.add_argument("--renormalize", action=argparse.BooleanOptionalAction, default=None,
                        help="renormalize interpolated normals per fragment (Phong shading)")
    parser.add_argument("--kernels", choices=KERNELS)
    parser.add_argument("--samples", type=int, choices=SAMPLE_COUNTS,
                        help="samples per pixel: above 1 the colour is anti-aliased (the other outputs stay at the "
                             "pixel centre)")
    parser.add_argument("--sample-shading", choices=SAMPLE_SHADINGS,
                        help="with --samples above 1: light every sample (sample), or each triangle once per pixel "
                             "(pixel: multisampling, cheaper)")
    parser.add_argument("--device", help="OpenCL device index or name part (see `clshade info`)")


def _output_names(text: str) -> tuple[str, ...]:
    """--outputs' comma list, checked as the parse goes (one line, exit 2, before any scene is read)."""
    names = tuple(name.strip() for name in text.split(","))
    if "" in names:
        raise argparse.ArgumentTypeError(f"empty name in {text!r}: give a comma list of {', '.join(OUTPUTS)}")
    try:
        validate_outputs(names)
    except UsageError as error:
        raise argparse.ArgumentTypeError(str(error).removeprefix("outputs: ")) from None
    return names


def _check_destinations(args: argparse.Namespace) -> None:
    """What render writes where, refused before anything is rendered when there is nothing to write or outputs
    have nowhere to go."""
    if args.outputs is not None and args.npz is None and args.sheet is None:
        raise ClshadeError("render: --outputs needs --npz OUT.npz and/or --sheet OUT.png to write them to")
    for flag, path in (("--npz", args.npz), ("--sheet", args.sheet)):
        if path is not None and args.outputs is None:
            raise ClshadeError(f"render: {flag} needs --outputs NAMES (for the colour alone: --outputs color)")
    if args.output is None and args.npy is None and args.outputs is None:
        raise ClshadeError("render: nothing to write: give -o OUT.png, --npy OUT.npy, or --outputs NAMES with "
                           "--npz OUT.npz / --sheet OUT.png")


def _save_npz(path: Path, arrays: Mapping[str, np.ndarray]) -> None:
    # through an open file: np.savez_compressed would add ".npz" to a name without it
    try:
        with open(path, "wb") as file:
            np.savez_compressed(file, **arrays)
    except OSError as error:
        raise ClshadeError(f"{path}: cannot write: {error}") from None


def _render(args: argparse.Namespace) -> None:
    from clshade.api import render
    from clshade.default_scene import default_scene
    from clshade.images import save_png
    from clshade.scenefile import parse_size

    _check_destinations(args)
    size = parse_size(args.size) if args.size is not None else None
    scene = default_scene() if args.scene is None else args.scene
    wants_color = args.output is not None or args.npy is not None
    # one render: the colour, when -o/--npy wants it, comes from the same frame as the outputs
    outputs = None if args.outputs is None else tuple(args.outputs) + (("color",) if wants_color else ())
    rendered = render(scene, method=args.method, model=args.model, size=size, device=args.device, cull=args.cull,
                      precision=args.precision, math=args.math, renormalize=args.renormalize,
                      kernels=args.kernels, samples=args.samples, sample_shading=args.sample_shading,
                      min_ssim=args.min_ssim, choice_cache=not args.no_choice_cache, outputs=outputs)
    frame = None if outputs is None else rendered
    image = rendered if frame is None else frame["color"] if "color" in frame else None
    if args.output is not None:
        save_png(args.output, image)
    if args.npy is not None:
        try:
            np.save(args.npy, image)
        except OSError as error:
            raise ClshadeError(f"{args.npy}: cannot write: {error}") from None
    if args.npz is not None:
        _save_npz(args.npz, frame)
    if args.sheet is not None:
        from clshade.sheet import save_sheet
        height, width = next(iter(frame.values())).shape[:2]
        name = "built-in scene" if args.scene is None else args.scene.name
        save_sheet(args.sheet, frame, title=f"{name} {width}x{height}")


def _compare(args: argparse.Namespace) -> None:
    from clshade.compare import compare
    from clshade.images import load_image

    try:
        result = compare(load_image(args.a), load_image(args.b))
    except UsageError as error:
        raise UsageError(f"compare {args.a} {args.b}: {error}") from None
    print(f"SSIM {result.ssim:.6f}")
    print(f"PSNR {result.psnr:.2f} dB")
    print(f"max abs error {result.max_abs:.6f}")


def _info(args: argparse.Namespace) -> None:
    from clshade.device import list_devices
    from clshade.device_choice import DEVICE_ENV, choose_device
    from clshade.probe import cache_path, probe

    devices = list_devices()
    for info in devices:
        kind = "simulator" if info.is_simulator else "CPU" if info.is_cpu else "GPU/other"
        fp64 = ", fp64" if info.has_fp64 else ""
        print(f"[{info.index}] {info.label} ({kind}, {info.device.version.strip()}{fp64})")
        # a simulator would take minutes over the probe frame
        print("    not probed (a simulator: used only when named)" if info.is_simulator
              else f"    {probe(info, refresh=args.probe)}")
    chosen = choose_device(args.device)
    print(f"chosen: [{chosen.index}] {chosen.label}")
    print(f"rule: the fastest device whose kernels build and run (its probe frame, measured once per machine and "
          f"kept in {cache_path()}; --probe measures again), simulators only when named; choose another with "
          f"--device N|NAME or the environment variable {DEVICE_ENV}=N|NAME")


def _batch(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from clshade import batch
    from clshade.default_scene import default_scene
    from clshade.scenefile import load_scene, parse_size
    from clshade.views import orbit

    # everything is read and checked here, before a cluster is asked for or a task is sent
    scene = default_scene() if args.scene is None else load_scene(args.scene)
    options = {name: getattr(args, name) for name in ("method", "model", "cull", "precision", "math",
                                                      "renormalize", "kernels", "samples", "sample_shading")
               if getattr(args, name) is not None}
    if args.size is not None:
        options["size"] = parse_size(args.size)
    scene = scene.with_options(**options)
    cameras = orbit(scene.camera, args.orbit) if args.orbit is not None else batch.load_views(args.views)
    shard = batch.parse_shard(args.shard) if args.shard else (0, 1)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: expected at least 1, got {args.workers}")
    client = batch.connect(args.scheduler, args.workers) if args.scheduler or args.workers else None
    try:
        with tqdm(total=len(batch.views_of(cameras, shard)), unit="view",
                  disable=args.quiet or not sys.stderr.isatty()) as bar:
            summary = batch.run(scene, cameras, args.out, outputs=args.outputs, client=client, shard=shard,
                                device=args.device, on_view=lambda entry: bar.update())
    finally:
        if client is not None:
            client.close()
    print(summary)
    for error in summary.errors:
        print(f"batch: {error}", file=sys.stderr)
    return 1 if summary.failed else 0


def _warm(args: argparse.Namespace) -> None:
    from clshade.binaries import CACHE_ENV, cache_dir
    from clshade.default_scene import default_scene
    from clshade.device import list_devices
    from clshade.device_choice import choose_device
    from clshade.scenefile import load_scene, parse_size
    from clshade.warm import warm

    # every file is read and checked before anything is built
    scenes = [load_scene(path) for path in args.scenes] or [default_scene()]
    if args.size is not None:
        scenes = [scene.with_options(size=parse_size(args.size)) for scene in scenes]
    devices = ([info for info in list_devices() if not info.is_simulator] if args.device == "all"
               else [choose_device(args.device)])
    start, count = time.perf_counter(), 0
    for warmed in warm(scenes, devices):
        print(warmed, flush=True)
        count += 1
    folder = cache_dir()
    print(f"warm: {count} variants of {len(scenes)} scene(s) on {len(devices)} device(s) in "
          f"{time.perf_counter() - start:.1f} s; " + (f"binaries kept in {folder}" if folder else
                                                      f"no binaries kept ({CACHE_ENV} is empty)"))


def main(argv: Optional[Sequence[str]] = None) -> int:
    args = _parser().parse_args(argv)
    # --min-ssim says what it chose on clshade's logger; other libraries' loggers stay as they are
    handler = logging.StreamHandler()
    handler.setFormatter(logging.Formatter("%(message)s"))
    log = logging.getLogger("clshade")
    log.addHandler(handler)
    log.setLevel(logging.INFO)
    # mesh-loading warnings (unused materials, colours) are one line each, without source location
    warnings.formatwarning = lambda message, category, *rest: f"warning: {message}\n"
    try:
        status = {"render": _render, "compare": _compare, "info": _info, "batch": _batch,
                  "warm": _warm}[args.command](args)
    except ClshadeError as error:
        print(error, file=sys.stderr)
        return EXIT_USAGE
    return status or 0


if __name__ == "__main__":
    sys.exit(main())
