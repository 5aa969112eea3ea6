"""--min-ssim: the variant chosen on the probe meets the target on the full frame, on scenes the probe's design
was not tuned on."""
import pytest

from clshade import compare
from clshade.choose import candidates, choose_variant
from clshade.meshes import make_mesh
from clshade.procedural import uv_sphere
from clshade.reference import render_reference
from clshade.scene import Light, Material
from tests.scenes import scene_of, torus_scene


def coarse_shiny_sphere():
    shiny = Material(kd=(0.5, 0.5, 0.7), ks=(0.9, 0.9, 0.9), shininess=120.0, blinn_shininess=480.0)
    sphere = make_mesh("sphere", *uv_sphere(10, 20), material=shiny)
    lights = [Light("point", position=(1.2, 1.6, 3.0)), Light("ambient", color=(0.1, 0.1, 0.1))]
    return scene_of([sphere], lights, width=200, height=150, eye=(0.0, 0.3, 3.2), fov_y=50.0, model="blinn-phong")


SCENES = {"coarse-shiny-sphere": coarse_shiny_sphere, "torus-and-ball": lambda: torus_scene(180)}


@pytest.mark.parametrize("min_ssim", [0.95, 0.995])
@pytest.mark.parametrize("name", sorted(SCENES))
def test_the_choice_meets_the_target_at_full_resolution(device, name, min_ssim):
    scene = SCENES[name]()
    choice = choose_variant(scene, min_ssim, device=str(device.index))
    assert choice.met, choice.describe()
    options = choice.chosen.options
    from clshade import Renderer
    image = Renderer(scene.with_options(**options), device=device).render()
    full = compare(image, render_reference(scene, method="phong", renormalize=True))
    assert full.ssim >= min_ssim, (choice.describe(), full)
    # the chosen one is the fastest of those that met the target
    timed = [m for m in choice.measured if m.ms is not None]
    assert all(m.ssim >= min_ssim for m in timed) and choice.chosen.ms == min(m.ms for m in timed)


def test_the_model_stays_the_scenes_and_every_variant_is_a_candidate(device):
    scene = coarse_shiny_sphere()
    choice = choose_variant(scene, 0.9, device=str(device.index))
    assert len(choice.measured) == len(candidates(device.has_fp64))
    assert "model" not in choice.chosen.options   # the scene's own model is kept


def test_min_ssim_out_of_range_is_refused():
    with pytest.raises(ValueError, match="min_ssim"):
        choose_variant(coarse_shiny_sphere(), 1.5)
