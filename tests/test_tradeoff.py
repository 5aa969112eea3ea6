"""Smoke test of bench/tradeoff.py: one small built-in scene, every variant, the files it writes."""
from __future__ import annotations

import csv
import importlib
from pathlib import Path

import numpy as np
import pytest


BENCH = Path(__file__).resolve().parent.parent / "bench"


def test_tradeoff_writes_one_row_per_variant_and_its_files(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))   # the ideal images it keeps
    monkeypatch.syspath_prepend(str(BENCH))       # bench/ is scripts, not a package: tradeoff imports exact_sphere
    tradeoff = importlib.import_module("tradeoff")
    # The default device only: this tests the script, and the kernel tests already cover each compiler.
    rows_returned = tradeoff.run(["sphere-8x16"], (64, 64), 2, tmp_path)
    has_fp64 = any(r["precision"] == "float64" for r in rows_returned)

    with open(tmp_path / "tradeoff.csv", newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    assert reader.fieldnames == ["scene", "method", "model", "precision", "math", "renormalize", "kernels",
                                 "samples", "sample_shading", "ms", "rounds", "x_baseline", "x_low", "x_high", "ssim",
                                 "psnr", "max_abs", "ssim_exact"]
    expected = tradeoff.bench_variants(has_fp64)
    # every variant at one sample, and each method's accurate path at 4 and 16 samples (flat's once)
    assert len(rows) == len(expected) == (32 if has_fp64 else 16) + 10
    labels = [tradeoff.label({**r, "renormalize": r["renormalize"] == "True"}) for r in rows]
    assert sorted(labels) == sorted(tradeoff.label(v) for v in expected)      # each variant once
    for r in rows:
        assert r["scene"] == "sphere-8x16" and r["model"] == "phong"
        assert float(r["ms"]) > 0 and 0 < float(r["ssim"]) <= 1 and 0 <= float(r["ssim_exact"]) <= 1
        assert float(r["x_low"]) <= float(r["x_baseline"]) <= float(r["x_high"])
        assert 2 <= int(r["rounds"]) <= 2 + tradeoff.MAX_EXTRA_ROUNDS
    accurate = rows[labels.index("phong/f32/precise/renorm/spec")]
    assert float(accurate["x_baseline"]) == 1.0
    # against the ideal image, the area's mean, anti-aliasing is what brings the silhouettes closer
    smooth = rows[labels.index("phong/f32/precise/renorm/spec/x16s")]
    assert float(accurate["ssim"]) > 0.98 and float(smooth["ssim"]) > float(accurate["ssim"])
    assert float(smooth["ssim_exact"]) > float(accurate["ssim_exact"])
    assert (tmp_path / "tradeoff.md").read_text().startswith("# Speed against accuracy")
    for name in ("pareto.png", "gouraud_vs_phong_sphere-8x16.png", "silhouette_sphere-8x16.png"):
        assert (tmp_path / name).read_bytes().startswith(b"\x89PNG")


def test_tradeoff_on_a_dask_cluster_writes_the_same_rows(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    # each scene's rounds a task of a worker process, timed there: the same variants and images
    monkeypatch.syspath_prepend(str(BENCH))
    tradeoff = importlib.import_module("tradeoff")
    from clshade.batch import connect
    from clshade.device_choice import choose_device
    device = str(choose_device().index)
    here = tradeoff.run(["sphere-8x16"], (48, 48), 1, tmp_path / "here", device)
    with connect(workers=1) as client:
        try:
            there = tradeoff.run(["sphere-8x16"], (48, 48), 1, tmp_path / "there", device, client)
        finally:
            client.cluster.close()
    key = ("method", "precision", "math", "renormalize", "kernels", "samples", "sample_shading")
    assert [tuple(r[k] for k in key) for r in there] == [tuple(r[k] for k in key) for r in here]
    # the same images: accuracy is the same bits, timings are the workers' own
    assert [(r["ssim"], r["max_abs"], r["ssim_exact"]) for r in there] == \
        [(r["ssim"], r["max_abs"], r["ssim_exact"]) for r in here]
    assert all(r["ms"] > 0 for r in there)


def test_a_turn_settles_with_an_untimed_frame_then_takes_the_median(monkeypatch):
    # a fake clock that each drawn frame moves on by its own duration: the first (settling) frame is slow
    from clshade import timing
    now = [0.0]
    monkeypatch.setattr(timing.time, "perf_counter", lambda: now[0])
    durations = iter([0.050, 0.004, 0.030, 0.002])
    drawn = []

    def draw():
        drawn.append(next(durations))
        now[0] += drawn[-1]

    assert timing.TURN_FRAMES == 3
    assert abs(timing.settled_turn_ms(draw) - 4.0) < 1e-9    # the median of 4, 30 and 2 ms; the 50 ms frame untimed
    assert len(drawn) == 1 + timing.TURN_FRAMES


def test_the_rounds_come_in_passes_over_the_scenes_then_the_extra_rounds(monkeypatch):
    # a slow spell of the machine then falls on a share of every scene's rounds; time_scene is replaced by a record
    monkeypatch.syspath_prepend(str(BENCH))
    tradeoff = importlib.import_module("tradeoff")
    calls = []

    def time_scene(scene, device, rounds, earlier=None):
        calls.append((scene, list(rounds), None if earlier is None else earlier.shape[1]))
        return ["v", "w"], np.full((2, len(rounds) if earlier is None else 1), float(len(calls))), "fake"

    monkeypatch.setattr(tradeoff, "time_scene", time_scene)
    monkeypatch.setattr(tradeoff, "PASSES", 3)
    cases = [tradeoff.Case("a", "scene a"), tradeoff.Case("b", "scene b")]
    timed = tradeoff.time_scenes(cases, 7, None, progress=lambda done: None)
    assert calls == [("scene a", [0, 1, 2], None), ("scene b", [0, 1, 2], None), ("scene a", [3, 4], None),
                     ("scene b", [3, 4], None), ("scene a", [5, 6], None), ("scene b", [5, 6], None),
                     ("scene a", list(range(7, 7 + tradeoff.MAX_EXTRA_ROUNDS)), 7),
                     ("scene b", list(range(7, 7 + tradeoff.MAX_EXTRA_ROUNDS)), 7)]
    # each scene's times are its own passes', in order, then its extra rounds'
    assert timed[0][1][0].tolist() == [1, 1, 1, 3, 3, 5, 5, 7] and timed[1][1][0].tolist() == [2, 2, 2, 4, 4, 6, 6, 8]
    assert timed[0][0] == ["v", "w"] and timed[0][2] == "fake"
    # a pass on a device with other variants (float64 or not) is refused, not joined row by row
    other = iter([["v", "w"], ["v"]])
    monkeypatch.setattr(tradeoff, "time_scene", lambda scene, device, rounds, earlier=None:
                        (next(other), np.zeros((2, len(rounds))), "fake"))
    with pytest.raises(RuntimeError, match="a: its passes ran on devices with different variants"):
        tradeoff.time_scenes(cases[:1], 2, None, progress=lambda done: None)


def test_agree_counts_the_rows_within_the_limit_and_names_each_scenes_baselines(tmp_path, monkeypatch, capsys):
    monkeypatch.syspath_prepend(str(BENCH))
    tradeoff = importlib.import_module("tradeoff")
    agree = importlib.import_module("agree")
    base = {"scene": "s", **tradeoff.BASELINE, "model": "phong", "rounds": 15, "x_low": 1, "x_high": 1, "ssim": 1,
            "psnr": 40, "max_abs": 0, "ssim_exact": None}
    flat = {**base, "method": "flat"}
    tradeoff.write_csv([{**base, "ms": 10.0, "x_baseline": 1.0}, {**flat, "ms": 4.0, "x_baseline": 0.40}],
                       tmp_path / "a.csv")
    tradeoff.write_csv([{**base, "ms": 12.0, "x_baseline": 1.0}, {**flat, "ms": 5.4, "x_baseline": 0.45}],
                       tmp_path / "b.csv")
    assert agree.main([str(tmp_path / "a.csv"), str(tmp_path / "b.csv"), "--out", str(tmp_path / "t.md")]) == 1
    out = capsys.readouterr().out
    assert "within 10 %: 1 of 2 rows" in out and "largest 12.5 % (s, flat/f32/precise/spec: 0.400 and 0.450)" in out
    assert "s: baseline 10.00 and 12.00 ms (20 % apart), 1 rows outside" in out
    assert "| s | flat/f32/precise/spec | 0.40 | 0.45 | 12.5 |" in (tmp_path / "t.md").read_text()
    assert agree.main([str(tmp_path / "a.csv"), str(tmp_path / "b.csv"), "--within", "15"]) == 0
    # files that cannot be compared: named, exit status 2, no traceback
    tradeoff.write_csv([{**base, "ms": 10.0, "x_baseline": 1.0}], tmp_path / "c.csv")
    (tmp_path / "d.csv").write_text("scene,ms\ns,1\n")
    lines = (tmp_path / "a.csv").read_text().splitlines()
    (tmp_path / "f.csv").write_text("\n".join(lines[:2] + [lines[2][:40]]) + "\n")        # a row cut short
    (tmp_path / "g.csv").write_text((tmp_path / "a.csv").read_text().replace(",0.400,", ",0,"))
    (tmp_path / "h.csv").write_bytes(b"\xff\xfe" + (tmp_path / "a.csv").read_bytes())
    for other, why in (("c.csv", "different variants: only the first has s: flat/f32/precise/spec"),
                       ("d.csv", "d.csv: not a bench/tradeoff.py CSV (no method"), ("e.csv", "No such file"),
                       ("f.csv", "f.csv, line 3: samples must be a whole number, got None"),
                       ("g.csv", "g.csv, line 3: x_baseline must be a positive number, got '0'"),
                       ("h.csv", "h.csv: not a CSV file")):
        assert agree.main([str(tmp_path / "a.csv"), str(tmp_path / other)]) == 2
        assert why in capsys.readouterr().err
