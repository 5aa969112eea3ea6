"""Specialized kernels model only what the scene requires, and draw what the generic kernel draws."""
import dataclasses

import numpy as np
import pytest

import clshade.variant
from clshade import DeviceError, Renderer
from clshade.constants import MAX_SPECIALIZED_LIGHTS, PROGRAM_CACHE_SIZE
from clshade.scene import Material
from tests.matching import assert_matches_reference
from tests.scenes import THREE_LIGHTS, torus_scene

AMBIENT, POINT, DIRECTIONAL = THREE_LIGHTS


def with_lights(scene, lights):
    return dataclasses.replace(scene, lights=tuple(lights))


def with_materials(scene, *materials):
    meshes = tuple(dataclasses.replace(mesh, material=material) for mesh, material in zip(scene.meshes, materials))
    return dataclasses.replace(scene, meshes=meshes)


def assert_specialized_draws_the_generic_image(scene, device, method="phong"):
    """Both kernels held to the reference (they share lighting.h: agreeing with each other proves no equation),
    and to each other far more tightly."""
    renderer = Renderer(scene, device=device, method=method)
    generic = renderer.render(kernels="generic")
    specialized = renderer.render(kernels="specialized")
    # repeated squaring and pow round differently: a few ulps, far below one 8-bit step
    assert np.abs(specialized - generic).max() < 2e-5
    assert_matches_reference(renderer, kernels="specialized")
    assert_matches_reference(renderer, kernels="generic")
    return renderer


# the mixed rig's two point lights differ in position and attenuation, so neither of its terms is idle
NEAR_LAMP = dataclasses.replace(POINT, position=(-1.0, 0.8, 1.2), diffuse=(0.5, 0.6, 0.4), attenuation=(0.5, 0.4, 0.3))


@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("lights", [[AMBIENT], [POINT], [DIRECTIONAL], [DIRECTIONAL, AMBIENT, POINT, NEAR_LAMP], []],
                         ids=["ambient", "point", "directional", "mixed", "none"])
def test_specialized_kernels_match_generic_ones_and_the_reference(device, method, lights):
    scene = with_lights(torus_scene(48), lights)
    renderer = assert_specialized_draws_the_generic_image(scene, device, method)
    variant = renderer.variant()
    direct = [light for light in lights if light.type != "ambient"]
    assert variant.light_types is not None and len(variant.light_types) == len(direct)
    assert variant.ambient == any(light.type == "ambient" for light in lights)


def test_past_the_light_limit_the_generic_kernel_is_used(device):
    many = [dataclasses.replace(POINT, position=(np.cos(k), 2.0, np.sin(k)), diffuse=(0.1, 0.1, 0.1))
            for k in range(MAX_SPECIALIZED_LIGHTS + 1)]
    renderer = Renderer(with_lights(torus_scene(32), many), device=device)
    assert renderer.variant().light_types is None
    assert_matches_reference(renderer)


@pytest.mark.parametrize("exponents, unrolled, looped, limit", [
    ((24.0, 24.0), (24,), False, 4),     # one exponent for every mesh: unrolled at compile time
    ((24.0, 7.0), (7, 24), False, 4),    # two: both unrolled, each lane taking its own
    ((24.0, 7.0), None, True, 1),        # past the limit: squaring over each one's bits at run time
    ((24.0, 7.5), None, False, 4),       # not an integer: pow
    ((0.0, 0.0), (0,), False, 4),        # 0^0 = 1 where lit
])
def test_integer_exponents_are_raised_by_repeated_squaring(device, monkeypatch, exponents, unrolled, looped, limit):
    monkeypatch.setattr(clshade.variant, "MAX_SPECIALIZED_EXPONENTS", limit)
    scene = with_materials(torus_scene(48), *(Material(kd=(0.6, 0.3, 0.2), ks=(0.6, 0.6, 0.6), shininess=e,
                                                       blinn_shininess=e) for e in exponents))
    for method in ("gouraud", "phong"):
        renderer = assert_specialized_draws_the_generic_image(scene, device, method)
        variant = renderer.variant()
        assert (variant.exponents, variant.integer_exponents) == (unrolled, looped)


def test_terms_that_cannot_contribute_are_compiled_out(device):
    matte = Material(kd=(0.6, 0.3, 0.2), ks=(0.0, 0.0, 0.0))
    scene = with_lights(with_materials(torus_scene(48), matte, matte), [POINT, DIRECTIONAL])
    renderer = assert_specialized_draws_the_generic_image(scene, device)
    variant = renderer.variant()
    assert not variant.specular and not variant.ambient
    assert {"-DNO_SPECULAR", "-DNO_AMBIENT"} <= set(variant.shade_options())
    assert "-DNO_SPECULAR" not in renderer.variant(kernels="generic").shade_options()


def test_variant_keys_and_the_bounded_kernel_cache(device):
    renderer = Renderer(torus_scene(16), device=device)
    seen = set()
    for method in ("flat", "gouraud", "phong"):
        for model in ("phong", "blinn-phong"):
            for math in ("precise", "fast"):
                for renormalize in (True, False):
                    renderer.render(method=method, model=model, math=math, renormalize=renormalize)
                    seen.add(renderer.variant(method=method, model=model, math=math, renormalize=renormalize))
    assert len(seen) == 24
    assert len(renderer.device._programs) <= PROGRAM_CACHE_SIZE


def test_float64_needs_the_fp64_extension(device, monkeypatch):
    renderer = Renderer(torus_scene(16), device=device)
    monkeypatch.setattr(type(device), "has_fp64", property(lambda self: False))
    with pytest.raises(DeviceError, match="cl_khr_fp64"):
        renderer.render(precision="float64")


@pytest.mark.parametrize("model", ["phong", "blinn-phong"])
def test_fast_math_and_float64_stay_close_to_the_reference(device, model):
    renderer = Renderer(torus_scene(128), device=device, model=model)
    fast = renderer.render(math="fast")
    assert np.isfinite(fast).all()
    # native_ functions' accuracy is the implementation's: 2e-2 (five 8-bit steps), as in test_extremes
    assert_matches_reference(renderer, math="fast", max_abs=2e-2)
    if device.has_fp64:
        assert_matches_reference(renderer, precision="float64")
