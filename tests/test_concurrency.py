"""Renderers in threads, and a Renderer over hundreds of updates (issue 19).

Two Renderers of different scenes draw at once in two threads, with separate ComputeDevices (a queue each) and with
one shared (its in-order queue serves both). Either way they share the process's context and built programs for the
device: each Renderer makes its own kernel objects from the shared programs and sets their arguments itself, so
what the threads share is the program cache and, in the second case, the queue, which OpenCL makes safe to enqueue
to from several threads. Every frame a thread draws must be the
bits its Renderer drew alone, before the threads started, for the same camera and output. Where two renderers
set the arguments of one shared kernel object instead, the process crashes in the shared case
(malloc_consolidate(): invalid chunk size).

ComputeDevice.program()'s cache takes a lock, so a thread's hit cannot race another's eviction; these renderers
build far fewer than PROGRAM_CACHE_SIZE (64) programs, and a race of that kind would be too rare to test.

Over 240 updates of the camera and the lights, a Renderer keeps no more OpenCL objects (counted by its context's
reference count, which every buffer, kernel, program and queue holds), no larger caches and no more process memory
than after a warm-up, and its last frame is a fresh Renderer's.
"""
from __future__ import annotations

import dataclasses
import gc
import threading
from functools import lru_cache

import numpy as np
import pytest

from clshade import Renderer
from clshade.constants import PLAN_CACHE_SIZE, PROGRAM_CACHE_SIZE, VARIANT_CACHE_SIZE
from clshade.device import ComputeDevice
from clshade.meshes import make_mesh
from clshade.procedural import torus, uv_sphere
from clshade.reference import render_reference_frame
from clshade.scene import Camera, Light, Material
from tests.matching import MAX_ABS, MAX_TIE_FRACTION, MIN_SSIM, match_frames
from tests.scenes import THREE_LIGHTS, quad_mesh, scene_of

OUTPUTS = ("float32", "uint8", "ids")


def ring_scene(size: int = 40):
    ring = make_mesh("torus", *torus(24, 12), material=Material(kd=(0.7, 0.3, 0.2), ks=(0.5, 0.5, 0.5),
                                                                 shininess=24.0))
    ball = make_mesh("ball", *uv_sphere(8, 16, 0.4), material=Material(kd=(0.2, 0.5, 0.8)))
    return scene_of([ring, ball], THREE_LIGHTS, width=size, height=size, eye=(0.3, 1.8, 2.6), fov_y=50.0,
                    background=(0.1, 0.1, 0.1))


def wall_scene():
    """Another size, other meshes and lights, Gouraud shading: other kernels and buffers than ring_scene's."""
    lights = (Light("ambient", color=(0.1, 0.1, 0.15)), Light("directional", direction=(0.3, 1.0, 0.6)))
    ball = make_mesh("ball", *uv_sphere(10, 20, 0.5), material=Material(kd=(0.9, 0.7, 0.2), shininess=8.0))
    return scene_of([quad_mesh(z=-0.6, size=1.4, material=Material(kd=(0.3, 0.8, 0.4))), ball], lights, width=36,
                    height=28, eye=(0.4, 0.2, 2.4), method="gouraud", background=(0.0, 0.0, 0.2))


SCENES = {"ring": ring_scene, "wall": wall_scene}
CAMERAS = {
    "ring": (Camera(eye=(0.3, 1.8, 2.6), target=(0.0, 0.0, 0.0), fov_y=50.0),
             Camera(eye=(2.0, 1.0, 2.0), target=(0.0, 0.2, 0.0), fov_y=40.0)),
    "wall": (Camera(eye=(0.4, 0.2, 2.4), target=(0.0, 0.0, 0.0)),
             Camera(eye=(-1.0, 0.6, 2.0), target=(0.0, 0.0, -0.3), fov_y=55.0)),
}


def _draw(renderer: Renderer, output: str) -> np.ndarray:
    if output == "ids":
        return renderer.triangle_ids()
    return renderer.render(dtype=np.uint8 if output == "uint8" else np.float32)


@lru_cache(maxsize=None)
def reference_of(name: str, camera_index: int):
    scene = dataclasses.replace(SCENES[name](), camera=CAMERAS[name][camera_index])
    image, visibility = render_reference_frame(scene)
    return image, visibility.triangle


@pytest.mark.parametrize("sharing", ["own devices", "one shared ComputeDevice"])
def test_two_renderers_in_two_threads_draw_what_each_draws_alone(device, sharing):
    shared = ComputeDevice(device) if sharing != "own devices" else None
    renderers = {name: Renderer(make(), device=shared or ComputeDevice(device)) for name, make in SCENES.items()}
    # each renderer's frames alone, for both cameras and every output
    alone = {}
    for name, renderer in renderers.items():
        for index, camera in enumerate(CAMERAS[name]):
            renderer.update(camera=camera)
            for output in OUTPUTS:
                alone[name, index, output] = _draw(renderer, output)
    # the two scenes' frames differ, so a frame drawn from the other renderer's buffers would show
    assert alone["ring", 0, "float32"].shape != alone["wall", 0, "float32"].shape

    start = threading.Barrier(len(renderers))
    problems: list[str] = []
    counts = {name: 0 for name in renderers}

    def draw_many(name: str, renderer: Renderer) -> None:
        try:
            start.wait(timeout=60)
            for round_ in range(12):
                for index, camera in enumerate(CAMERAS[name]):
                    renderer.update(camera=camera)
                    for output in OUTPUTS:
                        frame = _draw(renderer, output)
                        counts[name] += 1
                        if not np.array_equal(frame, alone[name, index, output]):
                            differ = (frame != alone[name, index, output]).reshape(frame.shape[0], -1).any(1)
                            problems.append(f"{name} round {round_} camera {index} {output}: rows "
                                            f"{np.flatnonzero(differ).tolist()} differ")
        except Exception as error:   # reported by the main thread
            problems.append(f"{name}: {type(error).__name__}: {error}")

    threads = [threading.Thread(target=draw_many, args=item) for item in renderers.items()]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=300)
    assert not any(thread.is_alive() for thread in threads), "a drawing thread hung"
    assert not problems, "\n".join(problems[:20])
    assert counts == {name: 12 * 2 * len(OUTPUTS) for name in renderers}

    # and what they drew is the reference's (the last camera's, where the threads left them)
    for name, renderer in renderers.items():
        reference, reference_ids = reference_of(name, len(CAMERAS[name]) - 1)
        result = match_frames(alone[name, 1, "float32"], alone[name, 1, "ids"], reference, reference_ids)
        assert result.id_mismatches <= MAX_TIE_FRACTION * max(result.covered, 1), (name, result)
        assert result.max_abs <= MAX_ABS and result.ssim >= MIN_SSIM, (name, result)


# -- hundreds of updates -----------------------------------------------------------------------------------------

def _rss_kib() -> int:
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    raise AssertionError("no VmRSS in /proc/self/status")


def _orbit(step: int) -> Camera:
    angle = 2.0 * np.pi * step / 97.0
    return Camera(eye=(2.8 * np.sin(angle), 1.2 + 0.5 * np.cos(3.0 * angle), 2.8 * np.cos(angle)),
                  target=(0.0, 0.0, 0.0), fov_y=45.0 + 10.0 * np.sin(angle))


def _lights(step: int) -> list[Light]:
    """THREE_LIGHTS moved and recoloured: the same kinds, so the specialized kernels still fit; every fifth
    step drops the directional light, which needs kernels of its own (built once, then cached)."""
    ambient, point, directional = THREE_LIGHTS
    phase = step / 13.0
    point = dataclasses.replace(point, position=(2.0 * np.cos(phase), 2.0, 2.0 * np.sin(phase)),
                                diffuse=(0.9, 0.5 + 0.4 * np.sin(phase), 0.7))
    rig = [dataclasses.replace(ambient, color=(0.2, 0.15, 0.1 + 0.05 * np.cos(phase))), point]
    return rig if step % 5 == 4 else rig + [directional]


def _state(renderer: Renderer) -> dict[str, int]:
    gc.collect()
    return {"context references": renderer.device.context.reference_count, "plans": len(renderer._plans),
            "variants": len(renderer._variants),
            "device programs": len(renderer.device._programs), "builds": renderer.device.builds}


def test_hundreds_of_updates_keep_buffers_caches_and_memory_bounded(device):
    # 240 steps: a new camera every step and new lights every other, each followed by frames of the outputs and
    # methods the step's number picks, so plans and kernel arguments are made again after each update.
    scene = ring_scene(64)
    renderer = Renderer(scene, device=device)
    methods = ("phong", "gouraud", "flat")

    def step(number: int) -> None:
        renderer.update(camera=_orbit(number), lights=_lights(number) if number % 2 == 0 else None)
        renderer.render(method=methods[number % 3], dtype=(np.float32, np.uint8)[number // 3 % 2])
        if number % 4 == 0:
            renderer.triangle_ids()

    # warm-up: every combination of light rig, method and output is drawn; the step's pattern repeats every 60
    # steps (what a cache holds right after an update depends on it), so the state is compared 60 steps apart
    for number in range(60):
        step(number)
    warm, rss = _state(renderer), _rss_kib()
    assert warm["plans"] <= PLAN_CACHE_SIZE and warm["variants"] <= VARIANT_CACHE_SIZE
    assert warm["device programs"] <= PROGRAM_CACHE_SIZE
    for number in range(60, 240):
        step(number)
        if number % 60 == 59:
            assert _state(renderer) == warm, number
    # the process's memory, which grew by 28 KiB here: a renderer that kept each frame's image (12 to 48 KiB at
    # 64 x 64) or each update's buffers would grow by MiBs over 180 steps
    grown = _rss_kib() - rss
    assert grown < 2 * 1024, f"RSS grew by {grown} KiB over 180 updates"

    last = _orbit(239), _lights(238)
    fresh = Renderer(dataclasses.replace(scene, camera=last[0], lights=tuple(last[1])), device=device)
    for method in methods:
        for dtype in (np.float32, np.uint8):
            np.testing.assert_array_equal(renderer.render(method=method, dtype=dtype),
                                          fresh.render(method=method, dtype=dtype), err_msg=f"{method} {dtype}")
    np.testing.assert_array_equal(renderer.triangle_ids(), fresh.triangle_ids())
