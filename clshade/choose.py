"""Choosing for the user: the fastest variant whose SSIM against the accurate image meets a target.

Accuracy is measured on a probe, speed on the full frame: every variant is compared on the probe, and those
that meet the target are timed at full size (a crop's time is mostly the geometry stages, which would hide the
per-pixel cost the variants differ in).

The probe renders a crop of the frame at full resolution, placed where the most pixels are covered. At full
resolution a triangle spans as many pixels as in the final frame, so Gouraud's interpolation errors, facets and
fast-math noise have the same size there as they will have, which a reduced-resolution probe would change. And
since background pixels match exactly (SSIM 1 in their windows), the full frame's SSIM is at least about the
densest crop's: a variant that meets the target on the probe meets it on the frame.
"""
from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Optional, Union

import numpy as np

from clshade.compare import compare
from clshade.device import ComputeDevice
from clshade.device_choice import choose_device
from clshade.errors import UsageError
from clshade.renderer import Renderer
from clshade.reference import render_reference
from clshade.scene import KERNELS, MATHS, METHODS, Scene
from clshade.timing import median_frame_ms, warm_up

PROBE_SIDE = 128       # the probe crop's side in pixels (at most the image's)
TIMED_FRAMES = 3       # full-size frames timed per variant that meets the target, after one warm-up
COVERAGE_SIDE = 96     # the coverage map that places the crop is drawn this large at most


@dataclass(frozen=True)
class Measurement:
    options: dict
    ssim: float                  # against the accurate image of the probe crop
    ms: Optional[float] = None   # median time per full frame, readback included; timed only if it met the target

    @property
    def label(self) -> str:
        return label(self.options)


@dataclass(frozen=True)
class Choice:
    min_ssim: float
    chosen: Measurement
    measured: tuple[Measurement, ...]
    crop: tuple[int, int, int, int]

    @property
    def met(self) -> bool:
        return self.chosen.ssim >= self.min_ssim

    def describe(self) -> str:
        x0, y0, w, h = self.crop
        verdict = "the fastest that meets it" if self.met else "none met it: the most accurate"
        timing = f", {self.chosen.ms:.1f} ms per frame" if self.chosen.ms is not None else ""
        return (f"min-ssim {self.min_ssim}: chose {self.chosen.label} ({verdict}): SSIM {self.chosen.ssim:.5f} "
                f"on the {w}x{h} probe at ({x0}, {y0}){timing}; "
                f"{sum(m.ssim >= self.min_ssim for m in self.measured)} of {len(self.measured)} variants met it")


def label(options: dict) -> str:
    """A variant's short name: phong/f32/fast/renorm/spec (flat and Gouraud have no renormalize part), and with
    samples x4s or x16p (supersampled or multisampled)."""
    parts = [options["method"], "f32" if options["precision"] == "float32" else "f64", options["math"]]
    parts += ["renorm" if options["renormalize"] else "raw"] if options["method"] == "phong" else []
    parts.append("spec" if options["kernels"] == "specialized" else "gen")
    if int(options.get("samples", 1)) > 1:
        parts.append(f"x{options['samples']}{options.get('sample_shading', 'sample')[0]}")
    return "/".join(parts)


def candidates(has_fp64: bool) -> list[dict]:
    """Every variant of the scene's model: renormalization only varies for Phong shading."""
    out = []
    precisions = ("float32", "float64") if has_fp64 else ("float32",)
    for method, precision, math, kernels in itertools.product(METHODS, precisions, MATHS, KERNELS):
        for renormalize in ((True, False) if method == "phong" else (True,)):
            out.append(dict(method=method, precision=precision, math=math, renormalize=renormalize,
                            kernels=kernels))
    return out


def densest_crop(scene: Scene, device: ComputeDevice) -> tuple[int, int, int, int]:
    """The PROBE_SIDE square (or the whole image, if smaller) holding the most covered pixels."""
    width, height = scene.output.width, scene.output.height
    side_w, side_h = min(PROBE_SIDE, width), min(PROBE_SIDE, height)
    scale = min(1.0, COVERAGE_SIDE / max(width, height))
    small = (max(1, round(width * scale)), max(1, round(height * scale)))
    coverage_renderer = Renderer(scene.with_options(size=small, method="flat"), device=device)
    covered = (coverage_renderer.triangle_ids() >= 0).astype(np.int64)
    # summed-area table: covered pixels of every window of the crop's size, on the small map
    win_w, win_h = max(1, round(side_w * scale)), max(1, round(side_h * scale))
    table = np.pad(covered.cumsum(0).cumsum(1), ((1, 0), (1, 0)))
    counts = table[win_h:, win_w:] - table[:-win_h, win_w:] - table[win_h:, :-win_w] + table[:-win_h, :-win_w]
    j, i = np.unravel_index(np.argmax(counts), counts.shape)
    x0 = min(width - side_w, round(i / scale))
    y0 = min(height - side_h, round(j / scale))
    return x0, y0, side_w, side_h


def choose_variant(scene: Scene, min_ssim: float, *, device: Union[None, str, ComputeDevice] = None) -> Choice:
    """Measures every variant on the probe crop and returns the fastest meeting `min_ssim` (in (0, 1]).
    device: a name (see clshade.device), or a ComputeDevice whose built kernels the caller goes on using."""
    if not 0.0 < min_ssim <= 1.0:
        raise UsageError(f"min_ssim: must be in (0, 1], got {min_ssim}")
    # one context: each variant is built once for the coverage map, the probe and the timed frames
    compute = device if isinstance(device, ComputeDevice) else ComputeDevice(choose_device(device))
    crop = densest_crop(scene, compute)
    accurate = render_reference(scene, method="phong", renormalize=True, crop=crop)
    probe = Renderer(scene, device=compute, crop=crop)
    scores = [(options, compare(probe.render(**options), accurate).ssim)
              for options in candidates(compute.info.has_fp64)]
    if not any(ssim >= min_ssim for _, ssim in scores):
        best = max(scores, key=lambda score: score[1])
        return Choice(min_ssim, Measurement(*best), tuple(Measurement(*s) for s in scores), crop)
    full = Renderer(scene, device=compute)
    warm_up(lambda: full.render(dtype=np.uint8))   # once: then each variant's first frame only builds it
    measured = [Measurement(options, ssim, median_frame_ms(full, TIMED_FRAMES, warm_up_s=0.0, **options)
                            if ssim >= min_ssim else None) for options, ssim in scores]
    chosen = min((m for m in measured if m.ms is not None), key=lambda m: m.ms)
    return Choice(min_ssim, chosen, tuple(measured), crop)

