"""The same bits from every process and every thread count (issue 19).

Setup counts each screen triangle into its tiles with atomics, and the bin stage writes the tile lists with
atomic cursors; a clipped triangle's further pieces take overflow slots by an atomic counter too. So the order
of a tile's list, and which slot a piece lands in, are the scheduling's: they change with the number of PoCL's
worker threads and from run to run. The image must not: the raster stage orders fragments by (depth, triangle
index, piece), never by list order.

The scene makes that order matter and the lists grow: 2400 sheets over a 3 x 3-tile frame, each in several
tiles (1.7 times the tile lists' first guess in all), most crossing the near plane (their further pieces
outgrow the overflow area's first 1024 slots). The second half is an exact copy of the first, in another mesh of
another colour, 1200 triangles (18 work-groups) away: wherever a sheet is in front, and hundreds of them are
somewhere, it ties in depth with its copy bit for bit, and only the tie rule (the lower index wins) decides which
colour shows. Every other sheet faces away, so the front-faces-first lists and the depth-based skipping of the
rest are drawn as well.

PoCL reads POCL_MAX_PTHREAD_COUNT when the runtime loads, so each thread count runs in its own process
(`python -c` of this module's `_child`, the device passed as CLSHADE_DEVICE=<index>, the children running at
once): one worker thread, three (more than a 2-core machine's cores, so the OS interleaves them too), and the
default in this process. Each draws every output REPEATS times: the race is a matter of chance, and each frame is
another draw. The children also report the device's max_compute_units and how many OS threads the process runs;
both follow the variable (each loaded PoCL platform starts that many workers), which shows that it reached the
runtime.

How much this can catch: with the depth test changed to let the later fragment win ties (`z <= best_z`), the
tie-rule test fails every time (906 pixels show a copy), and the cross-process test failed in both runs tried,
at threads=3 (678 and 1014 pixels differ); which frames differ is the scheduling's, so that one is a matter of
chance. Changing PoCL's thread count costs a process start each (importing clshade takes 2-4 s here). Intel's
runtime (TBB) takes no such variable: its children run on one CPU, and on all of them (the 3 of THREAD_COUNTS
capped at the machine's), by the process's CPU affinity, which its compute units then report.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np

from clshade import Renderer
from clshade.meshes import make_mesh
from clshade.reference import render_reference_frame
from clshade.scene import Light, Material
from tests.matching import MAX_ABS, MAX_TIE_FRACTION, match_frames
from tests.scenes import scene_of

ROOT = Path(__file__).resolve().parent.parent
SHEETS = 1200         # distinct sheets; each has an exact copy SHEETS triangles later
# PoCL's worker threads per child process: one, and more than this machine's two cores; this process draws
# with the default (the machine's cores), or where POCL_MAX_PTHREAD_COUNT is set here, a third child does
THREAD_COUNTS = (1, 3) + ((None,) if os.environ.get("POCL_MAX_PTHREAD_COUNT") else ())
REPEATS = 3   # frames of each output per process


def sheet_positions(count: int = SHEETS, seed: int = 19) -> np.ndarray:
    """(count, 3, 3) triangles 3 units from centre to corner in the tangent planes of a bowl,
    z = 0.5 + 0.5 (x^2 + y^2), at the points of a jittered grid over the view of an eye at z = 3: near its
    tangent point each plane is in front of the others, so hundreds of them show, and every one covers
    several tiles; all but the nearly flat ones in the middle reach the near plane (z = 2), which clips them."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(count)))
    row, column = np.divmod(np.arange(count), side)
    x = -1.6 + (column + rng.uniform(0.25, 0.75, count)) * (3.2 / side)
    y = -1.6 + (row + rng.uniform(0.25, 0.75, count)) * (3.2 / side)
    normal = np.stack([-x, -y, np.ones(count)], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    centre = np.stack([x, y, 0.5 + 0.5 * (x ** 2 + y ** 2)], axis=1)
    # two in-plane axes, then an equilateral triangle around the tangent point, turned at random
    u = np.cross(normal, [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(normal, u)
    angles = np.radians([90.0, 210.0, 330.0]) + rng.uniform(0.0, 2.0 * np.pi, (count, 1))
    corners = np.cos(angles)[:, :, None] * u[:, None] + np.sin(angles)[:, :, None] * v[:, None]
    return centre[:, None] + 3.0 * corners


@lru_cache(maxsize=1)
def tie_scene():
    positions = sheet_positions()
    faces = np.arange(3 * SHEETS).reshape(SHEETS, 3)
    faces[1::2] = faces[1::2, ::-1]   # every other sheet faces away from the eye
    flat = positions.reshape(-1, 3)
    sheets = make_mesh("sheets", flat, faces, normals="face", material=Material(kd=(0.8, 0.3, 0.2)))
    copies = make_mesh("copies", flat, faces, normals="face", material=Material(kd=(0.2, 0.4, 0.9)))
    lights = (Light("ambient", color=(0.2, 0.2, 0.2)),
              Light("point", position=(0.5, 1.0, 2.5), attenuation=(1.0, 0.05, 0.01)))
    return scene_of([sheets, copies], lights, width=96, height=96, near=1.0,
                    background=(0.1, 0.1, 0.1))


def _frames(renderer: Renderer) -> dict[str, np.ndarray]:
    return {"float32": renderer.render(), "uint8": renderer.render(dtype=np.uint8), "ids": renderer.triangle_ids()}


def _child(out_dir: str) -> None:
    """Run in a subprocess: draws the scene REPEATS times on the device CLSHADE_DEVICE names, a fresh Renderer's
    first frames (which outgrow the lists and are drawn again) among them, and writes the frames and what the
    runtime reports into out_dir. Each frame is another draw of the scheduling."""
    out = Path(out_dir)
    renderer = Renderer(tie_scene())   # the device from CLSHADE_DEVICE
    start = (renderer.buffers.overflow_capacity, renderer.buffers.tile_list_capacity)
    frames = [_frames(renderer) for _ in range(REPEATS)]
    for name in frames[0]:
        np.save(out / f"{name}.npy", np.stack([frame[name] for frame in frames]))
    info = {"device": renderer.device.info.index, "compute_units": renderer.device.info.device.max_compute_units,
            "os_threads": len(os.listdir("/proc/self/task")), "start": start,
            "grown": (renderer.buffers.overflow_capacity, renderer.buffers.tile_list_capacity)}
    (out / "info.json").write_text(json.dumps(info))


def _run_children(device, out: Path) -> dict:
    """Each of THREAD_COUNTS in its own process, all at once (the OS interleaves them further); returns each
    one's info."""
    code = "import sys; sys.path.insert(0, sys.argv[1]); from tests.test_determinism import _child; _child(sys.argv[2])"
    running = {}
    for threads in THREAD_COUNTS:
        (out / f"threads-{threads}").mkdir()
        env = dict(os.environ, CLSHADE_DEVICE=str(device.index))
        env.pop("POCL_MAX_PTHREAD_COUNT", None)
        cpus = None
        if threads is not None and device.pocl_version:
            env["POCL_MAX_PTHREAD_COUNT"] = str(threads)
        elif threads is not None:
            # other runtimes (Intel's, on TBB) size their pools by the CPUs the process may run on
            cpus = set(sorted(os.sched_getaffinity(0))[:threads])
        running[threads] = subprocess.Popen([sys.executable, "-c", code, str(ROOT), str(out / f"threads-{threads}")],
                                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                            text=True,
                                            preexec_fn=cpus and (lambda cpus=cpus: os.sched_setaffinity(0, cpus)))
    failures = []
    for threads, child in running.items():
        output, _ = child.communicate(timeout=300)
        if child.returncode != 0:
            failures.append(f"threads={threads} exited with {child.returncode}:\n{output}")
    assert not failures, "\n".join(failures)
    return {threads: json.loads((out / f"threads-{threads}" / "info.json").read_text()) for threads in THREAD_COUNTS}


@lru_cache(maxsize=1)
def reference_frame():
    image, visibility = render_reference_frame(tie_scene())
    return image, visibility.triangle


def test_frames_are_the_same_bits_in_every_process_and_thread_count(device, tmp_path):
    # this process first: on a cold start it leaves the kernels in PoCL's cache for the children
    renderer = Renderer(tie_scene(), device=device)
    here = [_frames(renderer) for _ in range(REPEATS)]
    expected = here[0]
    runs = _run_children(device, tmp_path)

    # the variable reached PoCL: the device reports it, and the process runs more worker threads with more
    for threads, info in runs.items():
        assert info["device"] == device.index
        if threads is not None:
            expected_units = threads if device.pocl_version else min(threads, len(os.sched_getaffinity(0)))
            assert info["compute_units"] == expected_units, (threads, info)
    by_units = sorted({info["compute_units"]: info["os_threads"] for info in runs.values()}.items())
    assert len(by_units) >= 2 and all(a[1] < b[1] for a, b in zip(by_units, by_units[1:])), by_units
    # the tile lists and the clipped pieces' overflow area outgrew their first sizes in every process
    for info in runs.values():
        assert info["grown"][0] > info["start"][0] and info["grown"][1] > info["start"][1], info

    drawn = {"here": {name: np.stack([frames[name] for frames in here]) for name in expected}}
    for threads in THREAD_COUNTS:
        drawn[f"threads={threads}"] = {name: np.load(tmp_path / f"threads-{threads}" / f"{name}.npy")
                                       for name in expected}
    for run, frames in drawn.items():
        for name, frame in expected.items():
            got = frames[name]
            assert got.dtype == frame.dtype and got.shape == (REPEATS,) + frame.shape, (run, name)
            for repeat, other in enumerate(got):
                differ = int((other != frame).reshape(frame.shape[0], frame.shape[1], -1).any(axis=-1).sum())
                assert differ == 0, f"{run}, {name} frame {repeat}: {differ} pixels differ"


def test_the_tie_rule_decides_and_the_frame_is_the_references(device):
    renderer = Renderer(tie_scene(), device=device)
    image, ids = renderer.render(), renderer.triangle_ids()
    # every pixel shows some sheet, and always the first of the two copies: the copies' colour never wins
    assert (ids >= 0).all()
    assert (ids < SHEETS).all(), f"{int((ids >= SHEETS).sum())} pixels show a copy, which ties and comes later"
    # hundreds of sheets show, so the ties are decided in many places, on both faces
    visible = np.unique(ids)
    assert len(visible) >= 200 and (visible % 2 == 0).any() and (visible % 2 == 1).any(), visible
    reference, reference_ids = reference_frame()
    result = match_frames(image, ids, reference, reference_ids)
    assert result.id_mismatches <= MAX_TIE_FRACTION * result.covered, result
    assert result.max_abs <= MAX_ABS, result
