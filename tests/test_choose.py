"""--min-ssim: the variant chosen meets the target against the ideal image of the whole frame, on scenes the
probe's design was not tuned on; the probe's estimate is the frame's SSIM where it probes every tile near
geometry; what can change the answer is all that is measured; the cache decides a second call."""
import functools
from dataclasses import replace

import numpy as np
import pytest

from clshade import Renderer, compare, default_scene
from clshade.accuracy import AccuracyProbe
from clshade.choose import candidates, choose_variant, costs_no_more, label
from clshade.errors import UsageError
from clshade.meshes import make_mesh
from clshade.procedural import uv_sphere
from clshade.reference import render_ideal
from clshade.scene import Light, Material
from tests.scenes import scene_of, torus_scene


def coarse_shiny_sphere():
    shiny = Material(kd=(0.5, 0.5, 0.7), ks=(0.9, 0.9, 0.9), shininess=120.0, blinn_shininess=480.0)
    sphere = make_mesh("sphere", *uv_sphere(10, 20), material=shiny)
    lights = [Light("point", position=(1.2, 1.6, 3.0)), Light("ambient", color=(0.1, 0.1, 0.1))]
    return scene_of([sphere], lights, width=200, height=150, eye=(0.0, 0.3, 3.2), fov_y=50.0, model="blinn-phong")


ACCURATE = dict(method="phong", precision="float32", math="precise", renormalize=True, samples=1)
SCENES = {"coarse-shiny-sphere": coarse_shiny_sphere, "torus-and-ball": lambda: torus_scene(180)}


@functools.lru_cache(maxsize=None)
def ideal(name):
    """The whole frame's ideal image, drawn once for every device and target."""
    return render_ideal(SCENES[name]())


@pytest.mark.parametrize("min_ssim", [0.95, 0.995])
@pytest.mark.parametrize("name", sorted(SCENES))
def test_the_choice_meets_the_target_on_the_whole_frame(device, name, min_ssim):
    scene = SCENES[name]()
    choice = choose_variant(scene, min_ssim, device=str(device.index), cache=False)
    assert choice.met and not choice.cached, choice.describe()
    image = Renderer(scene.with_options(**choice.chosen.options), device=device).render()
    whole = compare(image, ideal(name))
    assert whole.ssim >= min_ssim, (choice.describe(), whole)
    # only variants that met the target were timed, and the chosen one is the fastest of them or tied with it
    # (then the first of the tied in the candidates' order)
    timed = [m for m in choice.measured if m.ms is not None]
    assert all(m.meets(min_ssim) for m in timed) and choice.chosen in timed
    assert choice.chosen.ms == min(m.ms for m in timed) or "tied within the race's noise" in choice.describe()
    # a variant that drew another's frame bit for bit took its estimate and was raced as it
    by_label = {m.label: m for m in choice.measured}
    for m in choice.measured:
        assert m.twin is None or (m.ms is None and m.accuracy == by_label[m.twin].accuracy), m.label
    assert set(choice.costs) == {"probe", "variants", "race", "total"} and choice.costs["total"] > 0


def test_a_dearer_variant_is_measured_only_where_no_cheaper_one_met_the_target(device):
    choice = choose_variant(coarse_shiny_sphere(), 0.999, device=str(device.index), cache=False)
    for k, m in enumerate(choice.measured):
        cheaper_met = [c.label for c in choice.measured if costs_no_more(c.options, m.options) and c.meets(0.999)]
        if cheaper_met:
            assert m.accuracy is None, (m.label, cheaper_met)
        elif m.accuracy is None:   # else only an anti-aliased one slower than one that met the target is left out
            assert m.options["samples"] > 1 and any(c.meets(0.999) for c in choice.measured[:k]), m.label
    # at 0.999 this sphere (0.9983 at one sample) needs anti-aliasing: its silhouette's steps are the error left
    assert choice.chosen.options["samples"] > 1, choice.describe()


def test_what_costs_no_less_than_a_variant_found_too_slow_is_not_timed(monkeypatch):
    from clshade.accuracy import Estimate
    from clshade.choose import SLOWER, Measurement, _Learnt, _Session

    accurate = next(o for o in candidates(False) if o["method"] == "phong" and o["renormalize"]
                    and o["samples"] == 1 and o["math"] == "precise")
    flat_x4, flat_x16 = ({**accurate, "method": "flat", "samples": k, "sample_shading": "sample"} for k in (4, 16))
    gouraud_x4 = {**flat_x4, "method": "gouraud"}
    frame_ms = {label(accurate): 10.0, label(flat_x4): 10.0 * SLOWER + 1, label(gouraud_x4): 10.0 * SLOWER - 1}
    timed = []
    session = _Session(default_scene(), None, _Learnt(None), np.float32)   # no frame is drawn: times are given
    monkeypatch.setattr(session, "_frame_ms", lambda options: timed.append(label(options)) or frame_ms[label(options)])
    met = [Measurement(accurate, Estimate(0.9999, 0.0))]
    assert session._cannot_win(flat_x4, met)          # over SLOWER times as slow as the met variant
    assert session._cannot_win(flat_x16, met)         # costs no less than flat_x4: not timed
    assert not session._cannot_win(gouraud_x4, met)   # within SLOWER, and another method: it can still win
    assert label(flat_x16) not in timed and label(flat_x4) in timed and label(gouraud_x4) in timed


def test_candidates_come_cheapest_first_and_are_each_a_variant_once():
    options = candidates(True)
    assert len({label(o) for o in options}) == len(options) == 16 + 10
    assert all(o["kernels"] == "specialized" for o in options)
    for i, a in enumerate(options):
        for b in options[:i]:
            assert not costs_no_more(a, b), (label(a), label(b))   # no variant before one that costs no more
    x4 = {**options[0], "samples": 4, "sample_shading": "pixel"}
    assert costs_no_more(options[0], x4) and not costs_no_more(x4, {**x4, "samples": 16, "sample_shading": "sample"})
    assert len(candidates(False)) == 8 + 10


def test_the_probe_gives_the_frames_ssim_where_it_probes_every_tile(device):
    for size in ((80, 60), (5, 4)):
        scene = default_scene().with_options(size=size)
        renderer = Renderer(scene, device=device)
        probe = AccuracyProbe.of(renderer, ACCURATE)
        assert probe.exhaustive
        exact = render_ideal(scene)
        for dtype in (np.float32, np.uint8):   # the 8-bit frame's background differs from the scene's
            for method in ("flat", "gouraud", "phong"):
                image = renderer.render(method=method, dtype=dtype)
                estimate = probe.estimate(image)
                assert estimate.error == 0 and abs(estimate.ssim - compare(image, exact).ssim) < 1e-9


def test_a_frame_with_nothing_in_view_is_its_background(device):
    scene = default_scene().with_options(size=(64, 48))
    away = tuple(2.0 * np.asarray(scene.camera.eye) - np.asarray(scene.camera.target))   # looking the other way
    scene = replace(scene, camera=replace(scene.camera, target=away))
    renderer = Renderer(scene, device=device)
    probe = AccuracyProbe.of(renderer, ACCURATE)
    assert probe.exhaustive and probe.pixels == 0   # no ideal image drawn
    image = renderer.render(dtype=np.uint8)
    assert abs(probe.estimate(image).ssim - compare(image, render_ideal(scene)).ssim) < 1e-9
    with pytest.raises(UsageError, match="expected a 64x48 frame, got the shape"):   # another size: no estimate
        probe.estimate(image[:40])


def test_the_probe_samples_tiles_of_a_large_frame_and_its_estimate_holds(device):
    name = "coarse-shiny-sphere"
    scene = SCENES[name]()
    renderer = Renderer(scene, device=device)
    probe = AccuracyProbe.of(renderer, ACCURATE)
    assert not probe.exhaustive and probe.pixels <= 8192
    for method in ("flat", "gouraud", "phong"):
        image = renderer.render(method=method)
        estimate, whole = probe.estimate(image), compare(image, ideal(name)).ssim
        assert estimate.error > 0 and abs(estimate.ssim - whole) <= 3 * estimate.error, (method, estimate, whole)
        # the proxy carries each variant's own error: what the tiles estimate is small
        assert estimate.error < 1e-4 and abs(estimate.ssim - whole) < 2e-4, (method, estimate, whole)


def test_the_ssim_map_against_the_proxy_is_scikit_images():
    from skimage.metrics import structural_similarity
    from clshade.accuracy import _SimilarityMap
    rng = np.random.default_rng(7)
    a = rng.random((123, 97, 3))
    b = np.clip(a + rng.normal(0.0, 0.05, a.shape), 0.0, 1.0)
    b[40:80, 20:60] = a[40:80, 20:60]   # identical windows too
    _, expected = structural_similarity(a, b, data_range=1.0, channel_axis=-1, win_size=7, full=True)
    mine = _SimilarityMap(b)(a)   # in bands of rows where there are threads for them
    assert mine.shape == a.shape[:2]
    assert np.abs(mine - expected.mean(axis=-1))[3:-3, 3:-3].max() < 1e-5


def test_a_second_call_decides_from_the_cache(device, tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    scene = coarse_shiny_sphere()
    first = choose_variant(scene, 0.95, device=str(device.index))
    again = choose_variant(scene.with_options(method="flat"), 0.95, device=str(device.index))   # its own method
    assert again.cached and not first.cached and again.costs == {}
    assert label(again.chosen.options) == label(first.chosen.options) and again.chosen.ms == first.chosen.ms
    assert (tmp_path / "clshade" / "choices.json").exists()
    # another scene, or another size, is measured
    assert not choose_variant(scene.with_options(size=(160, 120)), 0.95, device=str(device.index)).cached
    # a corrupt cache is measured again, not trusted
    (tmp_path / "clshade" / "choices.json").write_text("{not json")
    assert not choose_variant(scene, 0.95, device=str(device.index)).cached


def test_the_model_stays_the_scenes_and_bad_arguments_are_refused():
    choice = choose_variant(coarse_shiny_sphere(), 0.9, cache=False)
    assert "model" not in choice.chosen.options   # the scene's own model is kept
    with pytest.raises(UsageError, match="min_ssim"):
        choose_variant(coarse_shiny_sphere(), 1.5)
    with pytest.raises(UsageError, match="dtype"):
        choose_variant(coarse_shiny_sphere(), 0.9, dtype=np.float64)


def test_min_ssim_chooses_samples_too_and_the_command_line_reports_its_cost(run_cli, tmp_path):
    import clshade
    with pytest.raises(UsageError, match="min_ssim chooses samples"):
        clshade.render(coarse_shiny_sphere(), min_ssim=0.9, samples=4)
    out = tmp_path / "out.png"
    code, _, err = run_cli("render", "--size", "64x48", "-o", out, "--min-ssim", "0.95", "--no-choice-cache")
    assert code == 0 and out.exists(), err
    assert "min-ssim 0.95: chose " in err and "against the ideal image" in err and "total" in err, err
