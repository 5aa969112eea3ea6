"""The probe's frame, in its child process (`python -m clshade.probe_frame INDEX LABEL REPORT`, started by
clshade.probe): the kernels held to the reference on a small scene, then the probe frame timed."""
from __future__ import annotations

import json
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

from clshade.compare import match_frames
from clshade.default_scene import default_scene
from clshade.device import list_devices
from clshade.meshes import make_mesh
from clshade.probe import PROBE_FRAMES, PROBE_SIZE, Probe
from clshade.procedural import torus
from clshade.reference import rasterize_reference, shade_reference
from clshade.renderer import Renderer
from clshade.scene import Light, Material
from clshade.timing import median_frame_ms


def _check_scene():
    """A small scene whose float64 reference takes a fraction of a second: a torus, 48 x 48, under the built-in
    scene's point and directional lights and a brighter ambient one, every term of a size that a wrong kernel
    moves by far more than the tolerance."""
    scene = default_scene(48, 48)
    material = Material(ka=(0.6, 0.5, 0.4), kd=(0.7, 0.4, 0.3), ks=(0.5, 0.5, 0.5), shininess=24.0,
                        blinn_shininess=96.0)
    lights = (Light("ambient", color=(0.3, 0.3, 0.3)), *scene.lights[1:])
    return replace(scene, meshes=(make_mesh("torus", *torus(24, 12), material=material),), lights=lights)


def _measure(index: int, label: str) -> Probe:
    """In the child: on device `index`, which must still be the one named `label`, every shading method of a
    small scene held to the float64 reference (the kernels must draw the right picture, not just any), then the
    probe frame timed."""
    devices = list_devices()
    if index >= len(devices) or devices[index].label != label:
        return Probe(False, error=f"device [{index}] is no longer {label!r}")
    try:
        start = time.perf_counter()
        renderer = Renderer(default_scene(*PROBE_SIZE), device=devices[index], method="phong")
        renderer.render()
        first_frame_s = time.perf_counter() - start
        frame_ms = median_frame_ms(renderer, PROBE_FRAMES)
        check = Renderer(_check_scene(), device=devices[index])
        visibility = rasterize_reference(check.scene)
        for method in ("flat", "gouraud", "phong"):
            result = match_frames(check.render(method=method), check.triangle_ids(method=method),
                                  shade_reference(check.scene, visibility, method=method), visibility.triangle)
            if result.id_mismatches > 0.001 * result.covered or result.max_abs > 2e-3:
                return Probe(False, error=f"{method} shading differs from the reference: {result}")
    except Exception as error:   # whatever the runtime raises is the probe's answer, as one line
        return Probe(False, error=" ".join(f"{type(error).__name__}: {error}".split())[:300])
    return Probe(True, first_frame_s=round(first_frame_s, 3), frame_ms=round(frame_ms, 3))


if __name__ == "__main__":
    # the answer goes to a file: a runtime may write to stdout
    Path(sys.argv[3]).write_text(json.dumps(asdict(_measure(int(sys.argv[1]), sys.argv[2]))))
