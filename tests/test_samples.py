"""Anti-aliasing (the contract's "Samples"): the kernels at 4 and 16 samples per pixel, supersampled and
multisampled, held to the float64 reference's samples; one sample is today's frame bit for bit; the other outputs
stay at the pixel centre; the reference's own mean checked against coverage worked out by hand."""
from dataclasses import replace

import numpy as np
import pytest

from clshade import Renderer
from clshade.meshes import make_mesh
from clshade.procedural import plane, torus
from clshade.constants import SUBPIXEL
from clshade.reference import (SAMPLE_POSITIONS, rasterize_reference, rasterize_samples, render_ideal,
                               render_reference)
from clshade.scene import Light, Material

from tests.matching import MAX_ABS
from tests.reference_scenes import make_mesh as plain_mesh, make_scene, pixel_to_world
from tests.scenes import THREE_LIGHTS, scene_of

# a float32 depth that flips which triangle wins moves one sample, 1 / S of a pixel's colour: such pixels are
# few and bounded, as single-sample ties are in tests/matching.py
MAX_FLIPPED_FRACTION = 2e-3


def torus_and_floor(**shading):
    """Silhouettes, a floor that reaches behind the eye (clipped at the near plane) and three lights."""
    ring = make_mesh("torus", *torus(24, 12))
    floor = make_mesh("floor", *plane(8.0, 3, y=-0.5))
    return scene_of([ring, floor], THREE_LIGHTS, width=72, height=48, eye=(0.0, 0.2, 2.5), near=0.3, **shading)


def assert_matches(image, reference, samples):
    difference = np.abs(image.astype(np.float64) - reference).max(axis=-1)
    off = difference > MAX_ABS
    assert off.mean() <= MAX_FLIPPED_FRACTION, f"{int(off.sum())} pixels off by more than {MAX_ABS}"
    assert difference.max() <= 2.0 / samples + MAX_ABS


@pytest.mark.parametrize("sample_shading", ["sample", "pixel"])
@pytest.mark.parametrize("samples", [4, 16])
@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
def test_samples_match_the_reference(device, method, samples, sample_shading):
    scene = torus_and_floor()
    image = Renderer(scene, device=device).render(method=method, samples=samples, sample_shading=sample_shading)
    reference = render_reference(scene, method=method, samples=samples, sample_shading=sample_shading)
    assert_matches(image, reference, samples)
    # and it is anti-aliased: the silhouettes differ from the single sample's
    assert np.abs(image - Renderer(scene, device=device).render(method=method)).max() > 0.1


def test_a_scene_file_s_samples_are_the_frame_s(device, tmp_path):
    scene = torus_and_floor(method="phong", sample_shading="pixel")
    scene = replace(scene, output=replace(scene.output, samples=4))
    image = Renderer(scene, device=device).render()
    assert_matches(image, render_reference(scene), 4)
    assert np.array_equal(image, Renderer(scene.with_options(samples=1), device=device).render(samples=4))


def test_one_sample_is_the_frame_without_samples_bit_for_bit(device):
    renderer = Renderer(torus_and_floor(), device=device)
    for method in ("flat", "gouraud", "phong"):
        plain = renderer.render(method=method, dtype=np.uint8)
        assert np.array_equal(renderer.render(method=method, dtype=np.uint8, samples=1, sample_shading="pixel"),
                              plain)


@pytest.mark.parametrize("sample_shading", ["sample", "pixel"])
def test_other_outputs_stay_at_the_pixel_centre(device, sample_shading):
    renderer = Renderer(torus_and_floor(), device=device)
    names = ("color", "triangle_id", "mask", "depth", "barycentrics")
    one = renderer.render(outputs=names)
    many = renderer.render(outputs=names, samples=16, sample_shading=sample_shading)
    assert np.array_equal(many["triangle_id"], one["triangle_id"])
    assert np.array_equal(many["mask"], one["mask"])
    # multisampling scales the barycentric sums by the triangle's area, which rounds differently
    np.testing.assert_allclose(many["barycentrics"], one["barycentrics"], atol=1e-5)
    np.testing.assert_allclose(many["depth"], one["depth"], rtol=1e-6)
    assert np.array_equal(many["color"], renderer.render(samples=16, sample_shading=sample_shading))


def test_samples_give_an_edge_s_coverage(device):
    """A white half-plane whose edge runs down the middle of a column of pixels: 4 rotated-grid samples put 2 of
    4 in it there (x offsets 3/8 and 1/8 are left of the middle), the 4 x 4 grid 8 of 16, the ideal grid half;
    one sample, the centre, lies on the edge (covered: a left edge)."""
    size, column = 8, 3
    x = pixel_to_world(column + 0.5, 0.0, size)[0]
    white = Material(ka=(1.0, 1.0, 1.0), kd=(0.0, 0.0, 0.0), ks=(0.0, 0.0, 0.0))
    half = plain_mesh([(x, -4.0, 0.0), (4.0, -4.0, 0.0), (4.0, 4.0, 0.0), (x, 4.0, 0.0)], [(0, 1, 2), (0, 2, 3)],
                      material=white)
    scene = make_scene([half], [Light("ambient", color=(1.0, 1.0, 1.0))], size=size, method="flat")
    renderer = Renderer(scene, device=device)
    for samples, expected in ((1, 1.0), (4, 0.5), (16, 0.5)):
        for image in (renderer.render(samples=samples), render_reference(scene, samples=samples)):
            assert np.allclose(image[:, column], expected, atol=1e-6), (samples, image[:, column, 0])
            assert np.all(image[:, :column] == 0.0) and np.all(image[:, column + 1:] == 1.0)
    assert np.allclose(render_ideal(scene)[:, column], 0.5)


def test_multisampling_lights_once_at_the_samples_mean():
    """Where every sample of a pixel shows one triangle, multisampling lights it once at the mean of the sample
    positions, which is the pixel centre for both patterns: the single sample's colour."""
    scene = torus_and_floor(method="phong")
    one = render_reference(scene)
    for samples in (4, 16):
        assert np.mean(SAMPLE_POSITIONS[samples], axis=0).tolist() == [0.5, 0.5]
        multi = render_reference(scene, samples=samples, sample_shading="pixel")
        offsets = np.asarray(SAMPLE_POSITIONS[samples]) * SUBPIXEL
        ids = rasterize_samples(scene, offsets).triangle.reshape(*one.shape[:2], samples)
        interior = np.all(ids == rasterize_reference(scene).triangle[..., None], axis=-1)
        assert 0.3 < interior.mean() < 0.95
        np.testing.assert_allclose(multi[interior], one[interior], atol=1e-9)
