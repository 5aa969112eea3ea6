"""Choosing for the user: the fastest variant whose SSIM against the ideal image meets a target.

Accuracy: each variant's frame (float32, or the 8-bit one a PNG holds) against the ideal image (the float64
reference integrated over each pixel), estimated by clshade.accuracy; a variant meets the target where the
estimate, less CONFIDENCE_Z times its standard error, does (the error is an indication, not a bound:
docs/tradeoff.md, "--min-ssim", gives how close bench/probe_accuracy.py found it; where one window holds the
geometry there is no error). Speed: the variants that meet it, timed in interleaved rounds
(clshade.timing.paired_ratio), their frames of the same type: each variant is built once. Where the race cannot
tell the fastest from others, the first of them in the candidates' order is the pick, so that a tie is settled
the same way every time.

Only what can change the answer is measured. A variant costs no more than another, by construction, where it
differs from it only in fewer samples (multisampled and supersampled are not ordered), float32 for float64, or
no renormalization (`costs_no_more`): such a variant is tried first, and where it meets the target the dearer one
is neither probed nor timed. Nor is an anti-aliased variant over SLOWER times as slow as one that has met the
target (the best of two frames each), or one that costs no less, by construction, than a variant found that
slow: it cannot be the fastest. A frame bit-identical to one probed already (fast math where the compiler emits
the same code) takes that one's estimate, and is raced as that one. Whether float64 helps at all is asked once, of
the accurate path at one sample: where it changes the SSIM by less than PRECISION_MATTERS the float64 variants are
dropped. Generic kernels are not offered: they compute what the
specialized ones do with the lights read at run time, as accurately, and were never faster (docs/tradeoff.md,
"What it shows"); for flat and Gouraud shading they cost a few per cent more, within noise, which would make a
pick between the two a coin toss.

What it learns (each probed variant's SSIM, the frame times that decided what to probe, each race's times and
pick) is kept per scene, size and device (CHOICES_FILE, keyed on the scene's content, the frame's dtype, clshade's
code, the reference's and the device's driver), so that the same call again decides from the cache at once;
`cache=False` measures afresh.
"""
from __future__ import annotations

import collections
import hashlib
import itertools
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Union

import numpy as np

from clshade.accuracy import AccuracyProbe, Estimate
from clshade import reference
from clshade.caches import cache_home, read_json, scene_digest, source_hash, write_json
from clshade.device import ComputeDevice
from clshade.device_choice import choose_device
from clshade.errors import UsageError
from clshade.probe import probe_key
from clshade.renderer import Renderer
from clshade.scene import MATHS, METHODS, SAMPLE_COUNTS, SAMPLE_SHADINGS, Scene
from clshade.timing import paired_ratio, timed_ms

CHOSEN_KEYS = ("method", "precision", "math", "renormalize", "kernels", "samples", "sample_shading")
CONFIDENCE_Z = 3.0          # a variant meets S where its SSIM estimate - CONFIDENCE_Z x its error does
PRECISION_MATTERS = 1e-5    # SSIM: float64's gain on the accurate path below which float64 variants are dropped
MIN_ROUNDS = 5              # interleaved timing: rounds before the race may stop
MAX_ROUNDS = 60              # cheap frames, the noisiest, fit many rounds in RACE_BUDGET_S
RACE_BUDGET_S = 1.0         # the race stops after this long once MIN_ROUNDS are done
TIE = 0.05                  # a contender this much slower than the leader (the median of their ratios) is tied
SLOWER = 1.5                # an anti-aliased variant this much slower than one that met S (best frames) is not probed
CLEARLY_SLOWER = 1.10       # a contender is out once the low end of its ratio's interval to the leader is above
CHOICES_FILE = "choices.json"
CACHED_SCENES = 64          # entries the cache keeps, the most recently written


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
    """The variants --min-ssim chooses from, cheapest first in each chain of `costs_no_more`: at one sample every
    method x math x renormalize (Phong shading only) x precision, and each method's accurate path (precise,
    renormalized, float32) at 4 and 16 samples, supersampled and (but flat, the same) multisampled."""
    out = []
    precisions = ("float32", "float64") if has_fp64 else ("float32",)
    for precision, method, math in itertools.product(precisions, METHODS, MATHS):
        for renormalize in ((False, True) if method == "phong" else (True,)):
            out.append(dict(method=method, precision=precision, math=math, renormalize=renormalize,
                            kernels="specialized", samples=1, sample_shading="sample"))
    for samples, method in itertools.product(SAMPLE_COUNTS[1:], METHODS):
        for shading in (SAMPLE_SHADINGS if method != "flat" else ("sample",)):
            out.append(dict(method=method, precision="float32", math="precise", renormalize=True,
                            kernels="specialized", samples=samples, sample_shading=shading))
    return sorted(out, key=lambda v: (v["samples"], v["precision"], v["renormalize"]))


def costs_no_more(a: dict, b: dict) -> bool:
    """Whether variant a, by construction, costs no more than variant b (another one)."""
    if a == b or a["method"] != b["method"] or a["math"] != b["math"] or a["kernels"] != b["kernels"]:
        return False
    shading_ok = a["samples"] == 1 or a["sample_shading"] == b["sample_shading"]
    return (a["samples"] <= b["samples"] and shading_ok and (a["precision"], b["precision"]) != ("float64", "float32")
            and a["renormalize"] <= b["renormalize"])


@dataclass(frozen=True)
class Measurement:
    options: dict
    accuracy: Optional[Estimate] = None   # against the ideal image; None: not probed (it could not be the fastest)
    ms: Optional[float] = None            # median ms per frame in the race; None: not timed
    twin: Optional[str] = None            # the label of an earlier variant whose frame this one's is, bit for bit

    @property
    def label(self) -> str:
        return label(self.options)

    def meets(self, min_ssim: float) -> bool:
        return self.accuracy is not None and self.accuracy.ssim - CONFIDENCE_Z * self.accuracy.error >= min_ssim


@dataclass(frozen=True)
class Choice:
    min_ssim: float
    chosen: Measurement
    measured: tuple[Measurement, ...]
    costs: dict = field(default_factory=dict)   # seconds: "probe", "variants", "race", "total"
    rounds: int = 0                             # of the race (0: decided from the cache, or one contender)
    cached: bool = False                        # decided from what an earlier call measured

    @property
    def met(self) -> bool:
        return self.chosen.meets(self.min_ssim)

    @property
    def runner_up(self) -> Optional[Measurement]:
        timed = sorted((m for m in self.measured if m.ms is not None and m is not self.chosen), key=lambda m: m.ms)
        return timed[0] if timed else None

    def describe(self) -> str:
        fastest = min(m.ms for m in self.measured if m.ms is not None)
        tie = "" if self.chosen.ms == fastest else f", tied within the race's noise with one at {fastest:.1f} ms"
        verdict = "the fastest that meets it" + tie if self.met else "none met it: the most accurate"
        timing = f", {self.chosen.ms:.1f} ms per frame" if self.chosen.ms is not None else ""
        nxt = self.runner_up
        lead = f"; next {nxt.label} {nxt.ms:.1f} ms" if nxt is not None and self.chosen.ms is not None else ""
        probed = [m for m in self.measured if m.accuracy is not None]
        twins = sum(m.twin is not None and m.meets(self.min_ssim) for m in self.measured)
        twins = f" ({twins} more drew the same frame as one of them: raced as it)" if twins else ""
        cost = ("decided from the cache of an earlier call" if self.cached else
                "cost " + ", ".join(f"{k} {v:.2f} s" for k, v in self.costs.items()))
        return (f"min-ssim {self.min_ssim}: chose {self.chosen.label} ({verdict}): SSIM {self.chosen.accuracy} "
                f"against the ideal image{timing}{lead}; {sum(m.meets(self.min_ssim) for m in probed)} of "
                f"{len(probed)} variants probed met it, {sum(m.ms is not None for m in self.measured)} timed"
                f"{f' in {self.rounds} rounds' if self.rounds else ''}{twins}; {cost}")


def choose_variant(scene: Scene, min_ssim: float, *, device: Union[None, str, ComputeDevice] = None,
                   dtype: type = np.float32, cache: bool = True) -> Choice:
    """The fastest variant whose SSIM against the ideal image meets `min_ssim` (in (0, 1]), or the most accurate
    where none does. device: a name (see clshade.device), or a ComputeDevice whose built kernels the caller goes
    on using. dtype: of the frames measured and timed, the caller's (numpy.float32 or numpy.uint8). cache: use and
    keep what earlier calls measured of this scene, size, dtype and device."""
    if not 0.0 < min_ssim <= 1.0:
        raise UsageError(f"min_ssim: must be in (0, 1], got {min_ssim}")
    if np.dtype(dtype) not in (np.dtype(np.uint8), np.dtype(np.float32)):
        raise UsageError(f"dtype: expected numpy.float32 or numpy.uint8, got {np.dtype(dtype)}")
    start = time.perf_counter()
    compute = device if isinstance(device, ComputeDevice) else ComputeDevice(choose_device(device))
    key = (f"{scene_digest(scene.with_options(**_defaults()))} | {np.dtype(dtype)} | {probe_key(compute.info)} | "
           f"reference {source_hash(Path(reference.__file__).parent, ('.py',))}")
    learnt = _Learnt(read_json(_cache_path()).get(key) if cache else None)
    session = _Session(scene, compute, learnt, dtype)
    measured = session.probe_all(min_ssim)
    # variants that draw the same frame compile to the same code (fast math, where the compiler ignores it): one
    # of them, the first, is raced
    contenders = [m for m in measured if m.meets(min_ssim) and m.label not in learnt.twins]
    if not contenders:
        best = max((m for m in measured if m.accuracy is not None), key=lambda m: m.accuracy.ssim)
        contenders = [best]
    entrants = " ".join(sorted(label(m.options) for m in contenders))
    if entrants in learnt.races:
        (times, pick), rounds = learnt.races[entrants], 0
    else:
        times, pick, rounds = session.race([m.options for m in contenders])
        learnt.races[entrants] = (times, pick)
    cached = rounds == 0 and not session.probed
    session.costs["race"] = time.perf_counter() - start - sum(session.costs.values())
    session.costs["total"] = time.perf_counter() - start
    measured = [Measurement(m.options, m.accuracy, times.get(m.label), learnt.twins.get(m.label)) for m in measured]
    chosen = next(m for m in measured if m.label == pick)
    if cache:
        _keep(key, learnt)
    return Choice(min_ssim, chosen, tuple(measured), {} if cached else dict(session.costs), rounds, cached)


def _defaults() -> dict:
    """The options --min-ssim chooses, set alike: a scene's own values of them do not change the choice."""
    return dict(method="phong", precision="float32", math="precise", renormalize=True, kernels="specialized",
                samples=1, sample_shading="sample")


class _Learnt:
    """What the cache holds of one scene, size, dtype and device: SSIM estimates, frame and race times, by label.
    A value of another shape (an older file, a hand edit) is not trusted: that variant is measured again."""

    def __init__(self, entry: object):
        entry = entry if isinstance(entry, dict) else {}
        self.accuracy: dict[str, Estimate] = {k: Estimate(*v) for k, v in _table(entry, "accuracy") if _pair(v)}
        # best frame times that decided whether a variant could be the fastest (Session._cannot_win)
        self.frame_ms: dict[str, float] = {k: v for k, v in _table(entry, "frame_ms") if _number(v) and v > 0}
        # variant -> the earlier variant whose frame its frame is, bit for bit
        self.twins: dict[str, str] = {k: v for k, v in _table(entry, "twins")
                                      if isinstance(v, str) and v in self.accuracy}
        # each race's entrants (their labels, sorted, space-separated) -> (their ms, the pick)
        self.races: dict[str, tuple[dict[str, float], str]] = {
            entrants: (race["ms"], race["pick"]) for entrants, race in _table(entry, "races") if _race(entrants, race)}


def _table(entry: dict, name: str) -> list:
    table = entry.get(name)
    return list(table.items()) if isinstance(table, dict) else []


def _number(value: object) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and np.isfinite(value)


def _race(entrants: str, race: object) -> bool:
    labels = entrants.split(" ")
    return (isinstance(race, dict) and isinstance(race.get("ms"), dict) and sorted(race["ms"]) == sorted(labels)
            and all(_number(v) and v > 0 for v in race["ms"].values()) and race.get("pick") in labels)


def _pair(value: object) -> bool:
    return isinstance(value, list) and len(value) == 2 and all(map(_number, value)) and value[1] >= 0


def _cache_path():
    return cache_home() / CHOICES_FILE


def _keep(key: str, learnt: _Learnt) -> None:
    entries = read_json(_cache_path())   # another process may have added scenes meanwhile
    entries[key] = {"accuracy": {k: [e.ssim, e.error] for k, e in learnt.accuracy.items()},
                    "frame_ms": learnt.frame_ms, "twins": learnt.twins,
                    "races": {entrants: {"ms": ms, "pick": pick} for entrants, (ms, pick) in learnt.races.items()},
                    "written": time.time()}
    newest = sorted(entries, key=lambda k: entries[k].get("written", 0) if isinstance(entries[k], dict) else 0)
    write_json(_cache_path(), {k: entries[k] for k in newest[-CACHED_SCENES:]})


class _Session:
    """One choice's renderer, probe and timings."""

    def __init__(self, scene: Scene, compute: ComputeDevice, learnt: _Learnt, dtype: type):
        self.scene, self.compute, self.learnt, self.dtype = scene, compute, learnt, dtype
        self._renderer: Optional[Renderer] = None
        self.costs: dict[str, float] = collections.defaultdict(float)   # seconds, in the order first spent
        self.probed = False          # whether any variant was probed in this call
        self._probe: Optional[AccuracyProbe] = None
        self._frames: dict[bytes, str] = {}         # the first variant probed to draw each frame, by its digest
        self._drawn: dict[str, np.ndarray] = {}     # the frame timed last of a variant not probed yet
        self._too_slow: list[dict] = []              # anti-aliased variants over SLOWER times as slow as a met one

    @property
    def renderer(self) -> Renderer:
        """Made at the first frame: a call decided from the cache uploads nothing."""
        if self._renderer is None:
            self._renderer = Renderer(self.scene, device=self.compute)
        return self._renderer

    def _accuracy(self, options: dict) -> Estimate:
        name = label(options)
        if name not in self.learnt.accuracy:
            if self._probe is None:
                start = time.perf_counter()
                self._probe = AccuracyProbe.of(self.renderer, _defaults())
                self.costs["probe"] = time.perf_counter() - start
            start = time.perf_counter()
            frame = self._drawn.pop(name, None)
            frame = self.renderer.render(dtype=self.dtype, **options) if frame is None else frame
            first = self._frames.setdefault(hashlib.blake2b(frame.tobytes(), digest_size=16).digest(), name)
            if first == name:
                self.learnt.accuracy[name] = self._probe.estimate(frame)
            else:   # variants that compile to the same code draw the same frame
                self.learnt.twins[name] = first
                self.learnt.accuracy[name] = self.learnt.accuracy[first]
            self.costs["variants"] += time.perf_counter() - start
            self.probed = True
        return self.learnt.accuracy[name]

    def _frame_ms(self, options: dict) -> float:
        """The best of two frames (the first builds the variant where it is new), the last kept for its probe."""
        name = label(options)
        if name not in self.learnt.frame_ms:
            start, best = time.perf_counter(), float("inf")
            for _ in range(2):
                tick = time.perf_counter()
                self._drawn[name] = self.renderer.render(dtype=self.dtype, **options)
                best = min(best, 1e3 * (time.perf_counter() - tick))
            self.learnt.frame_ms[name] = best
            self.costs["variants"] += time.perf_counter() - start
        return self.learnt.frame_ms[name]

    def _cannot_win(self, variant: dict, met: list[Measurement]) -> bool:
        """Whether a variant that has met the target already costs less by construction, or, for an anti-aliased
        variant, whether it is over SLOWER times as slow as the fastest that has (each's best of two frames), or
        costs no less by construction than one that was: either way this one cannot be the fastest. One-sample
        variants are all probed: none is much dearer than another, and a noisy frame would decide which of two
        twins is probed, and the pick's label would follow it."""
        if any(costs_no_more(m.options, variant) for m in met):
            return True
        if variant["samples"] == 1 or not met or label(variant) in self.learnt.accuracy:
            return False
        # the met variants' best frame only falls as more meet S: a variant too slow once stays too slow, and so
        # does every one that costs at least what it does (16 samples where 4 were too slow)
        if any(costs_no_more(slow, variant) for slow in self._too_slow):
            return True
        if self._frame_ms(variant) > SLOWER * min(self._frame_ms(m.options) for m in met):
            self._too_slow.append(variant)
            return True
        return False

    def probe_all(self, min_ssim: float) -> list[Measurement]:
        """Every candidate, cheapest first, probed where it can still be the fastest to meet min_ssim."""
        options = candidates(self.compute.info.has_fp64)
        if any(o["precision"] == "float64" for o in options):
            accurate = {**_defaults(), "precision": "float32"}
            gain = self._accuracy({**accurate, "precision": "float64"}).ssim - self._accuracy(accurate).ssim
            if gain < PRECISION_MATTERS:
                options = [o for o in options if o["precision"] == "float32" or label(o) in self.learnt.accuracy]
        measured: list[Measurement] = []
        for variant in options:
            if self._cannot_win(variant, [m for m in measured if m.meets(min_ssim)]):
                measured.append(Measurement(variant))
            else:
                measured.append(Measurement(variant, self._accuracy(variant)))
        self._drawn.clear()
        return measured

    def race(self, contenders: list[dict]) -> tuple[dict[str, float], str, int]:
        """Each contender's median ms per frame over interleaved rounds (the order rotated each round; each was
        built and drawn when it was probed), the pick, and the rounds run: at least MIN_ROUNDS, then until each
        other contender is, with 95 % confidence, tied with the leader (within TIE) or slower than that,
        RACE_BUDGET_S has passed, or MAX_ROUNDS; a contender clearly slower than the leader drops out after
        MIN_ROUNDS. The pick is the leader, or where others are tied with it (the median of their ratios within
        TIE), the first of those in the candidates' order: a tie is settled the same way every time."""
        draw: list[Callable[[], object]] = [lambda o=o: self.renderer.render(dtype=self.dtype, **o)
                                            for o in contenders]
        for frame in draw:                            # built already where probed in this process
            frame()
        times: list[list[float]] = [[] for _ in contenders]
        running, start, rounds = list(range(len(contenders))), time.perf_counter(), 0
        while rounds < MAX_ROUNDS and (rounds < MIN_ROUNDS or time.perf_counter() - start < RACE_BUDGET_S):
            for k in running[rounds % len(running):] + running[:rounds % len(running)]:
                times[k].append(timed_ms(draw[k]))
            rounds += 1
            if rounds < MIN_ROUNDS:
                continue
            if len(running) == 1:
                break
            # the running contenders drew a frame in every round: their times pair up round by round
            leader = min(running, key=lambda k: statistics.median(times[k]))
            intervals = {k: paired_ratio(times[k], times[leader])[1:] for k in running if k != leader}
            if all(low > 1.0 + TIE or high <= 1.0 + TIE for low, high in intervals.values()):
                break    # each other contender's interval lies within a tie of the leader, or beyond it
            running = [k for k in running if k == leader or intervals[k][0] <= CLEARLY_SLOWER]
        leader = min(running, key=lambda k: statistics.median(times[k]))
        ratios = {k: paired_ratio(times[k], times[leader]) for k in running if k != leader}
        tied = [k for k, (ratio, _, _) in ratios.items() if ratio <= 1.0 + TIE]
        pick = min([leader] + tied)   # contenders come in candidate order
        return ({label(o): statistics.median(t) for o, t in zip(contenders, times)}, label(contenders[pick]),
                rounds)
