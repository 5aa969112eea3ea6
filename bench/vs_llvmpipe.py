"""clshade against OpenGL on Mesa's llvmpipe: the same scene file, the same frames, in one run.

    pip install -e .[bench]        # moderngl; EGL and llvmpipe come from Mesa (Debian: libegl1 libegl-mesa0
                                   # libgl1-mesa-dri)
    python bench/vs_llvmpipe.py [SCENE] [--size 1920x1080] [--frames 10] [--rounds 3] [--device N]

Both warmed up, --frames frames each per round, readback into host memory included for both (clshade's
dtype=numpy.uint8 image against the peer's RGBA8 read), the default (accurate) variant, for flat, Gouraud and
Phong shading. The peer runs in its own process (see gl_peer.py), so the two never share the cores; they take
turns, --rounds rounds of the peer's frames then clshade's, so that a slow spell of a shared machine falls on
both rather than on one. It prints the medians over all rounds' frames, their ratio, the range of the rounds'
own ratios, and the SSIM between the two images, so that the speed is compared on the same picture. Without
SCENE it draws the built-in scene.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Optional

import numpy as np

import clshade
from clshade.scenefile import parse_size
from clshade.timing import frame_times_ms, machine_description
from gl_peer import PeerUnavailable   # the class only: the peer itself runs in a process of its own

PEER = Path(__file__).resolve().parent / "gl_peer.py"


def run_peer(scene_arg: str, size: str, methods: str, frames: int, out: Path) -> dict:
    done = subprocess.run([sys.executable, str(PEER), scene_arg, "--size", size, "--methods", methods,
                           "--frames", str(frames), "--out", str(out)], capture_output=True, text=True)
    if done.returncode != 0:
        return {"unavailable": f"the peer process failed: {done.stderr.strip().splitlines()[-1:]}"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def compare_with_peer(scene_path: Optional[Path], size: Optional[str] = None, frames: int = 10,
                      device: Optional[str] = None, methods: str = "flat,gouraud,phong", rounds: int = 3) -> dict:
    """Both renderers on one scene, taking turns: `rounds` rounds of the peer's frames then clshade's, each
    renderer warmed up in each, so that a slow spell of this shared machine falls on both. {"scene", "triangles",
    "size", "machine", "peer", "rows": [{"method", "clshade_ms", "llvmpipe_ms", "ratio", "round_ratios",
    "ssim"}]}, times the medians over all rounds' frames; raises PeerUnavailable with the reason where EGL or
    llvmpipe is missing."""
    scene = clshade.load_scene(scene_path) if scene_path else clshade.default_scene()
    if size:
        scene = scene.with_options(size=parse_size(size))
    out = scene.output
    size = f"{out.width}x{out.height}"
    method_list = methods.split(",")
    renderer = clshade.Renderer(scene, device=device)
    ours = {method: [] for method in method_list}
    theirs = {method: [] for method in method_list}
    round_ratios = {method: [] for method in method_list}
    with tempfile.TemporaryDirectory() as folder:
        for _ in range(rounds):
            peer = run_peer(str(scene_path.resolve()) if scene_path else "builtin", size, methods, frames,
                            Path(folder))
            if "unavailable" in peer:
                raise PeerUnavailable(peer["unavailable"])
            for method in method_list:
                our_times = frame_times_ms(renderer, frames, method=method)
                round_ratios[method].append(statistics.median(our_times) / statistics.median(peer["times"][method]))
                ours[method] += our_times
                theirs[method] += peer["times"][method]
        peer_images = {method: np.load(Path(folder) / f"{method}.npy") for method in method_list}
    rows = []
    for method in method_list:
        ours_ms, theirs_ms = statistics.median(ours[method]), statistics.median(theirs[method])
        ssim = clshade.compare(renderer.render(method=method, dtype=np.uint8), peer_images[method]).ssim
        rows.append({"method": method, "clshade_ms": ours_ms, "llvmpipe_ms": theirs_ms, "ratio": ours_ms / theirs_ms,
                     "round_ratios": round_ratios[method], "ssim": ssim})
    return {"scene": str(scene_path or "built-in"), "triangles": sum(len(m.faces) for m in scene.meshes),
            "lights": len(scene.lights), "size": size, "machine": machine_description(renderer.device.info.label),
            "device": renderer.device.info.label, "peer": peer["renderer"], "rounds": rounds, "rows": rows}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", type=Path)
    parser.add_argument("--size", help="replace the scene's output size, e.g. 1920x1080")
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--device")
    parser.add_argument("--methods", default="flat,gouraud,phong")
    parser.add_argument("--rounds", type=int, default=3, help="turns each renderer takes (default 3)")
    args = parser.parse_args()
    if args.frames < 1 or args.rounds < 1:
        parser.error("--frames and --rounds must be at least 1")
    try:
        result = compare_with_peer(args.scene, args.size, args.frames, args.device, args.methods, args.rounds)
    except PeerUnavailable as reason:
        print(f"vs_llvmpipe: the OpenGL peer is unavailable: {reason}", file=sys.stderr)
        return 2
    print(f"scene: {result['scene']}, {result['size']}, {result['triangles']} triangles, {result['lights']} lights")
    print(f"machine: {result['machine']}")
    print(f"peer:    {result['peer']}")
    print(f"medians of {result['rounds']} rounds x {args.frames} frames each, the renderers taking turns")
    print(f"{'method':>8} {'clshade ms':>11} {'llvmpipe ms':>12} {'ratio':>6} {'per round':>10} {'SSIM':>8}")
    for row in result["rows"]:
        spread = f"{min(row['round_ratios']):.2f}-{max(row['round_ratios']):.2f}"
        print(f"{row['method']:>8} {row['clshade_ms']:>11.1f} {row['llvmpipe_ms']:>12.1f} {row['ratio']:>6.2f} "
              f"{spread:>10} {row['ssim']:>8.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
