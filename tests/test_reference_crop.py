"""The float64 reference renderer's crop: a crop's triangle ids, barycentrics, depths, coverage and colours are
bit for bit the slice of the full image's (a torus scene, and a floor clipped by the near plane), and a crop
outside the image, empty or malformed is refused."""
from __future__ import annotations

import numpy as np
import pytest

from clshade.meshes import make_mesh
from clshade.procedural import plane, torus, uv_sphere
from clshade.reference import coverage_reference, rasterize_reference, render_reference
from clshade.scene import Material
from tests.reference_scenes import MATERIAL
from tests.scenes import THREE_LIGHTS, scene_of


def _crop_scenes():
    """A torus and a sphere (a few thousand triangles, a non-square image), and a floor grid that crosses the
    near plane and passes beside and behind the eye (clipped triangles, some wholly behind the eye)."""
    ring = make_mesh("torus", *torus(32, 16), material=MATERIAL)
    ball = make_mesh("ball", *uv_sphere(12, 24, 0.45), material=Material(kd=(0.2, 0.5, 0.8)))
    objects = scene_of([ring, ball], THREE_LIGHTS, width=64, height=40, eye=(0.3, 1.8, 2.6), fov_y=50.0,
                       background=(0.1, 0.2, 0.3))
    floor = make_mesh("floor", *plane(20.0, 16, y=-0.3), material=MATERIAL)
    grazing = scene_of([floor], THREE_LIGHTS, width=48, height=36, eye=(0.2, 0.0, 1.0), target=(0.0, -0.1, 0.0),
                       near=0.2, background=(0.3, 0.3, 0.3))
    return {"torus": objects, "grazing": grazing}


@pytest.mark.parametrize("name, crop", [
    ("torus", (20, 8, 17, 13)), ("torus", (46, 24, 18, 16)), ("torus", (0, 0, 64, 40)),
    ("grazing", (0, 14, 20, 15)), ("grazing", (30, 20, 18, 16)), ("grazing", (5, 0, 1, 36))],
    ids=["torus-inside", "torus-bottom-right-corner", "torus-whole", "grazing-left-edge",
         "grazing-bottom-right-corner", "grazing-one-column"])
def test_crop_is_the_slice_of_the_full_image(name, crop):
    scene = _crop_scenes()[name]
    x0, y0, w, h = crop
    window = (slice(y0, y0 + h), slice(x0, x0 + w))
    vis, cropped_vis = rasterize_reference(scene), rasterize_reference(scene, crop=crop)
    np.testing.assert_array_equal(cropped_vis.triangle, vis.triangle[window])
    np.testing.assert_array_equal(cropped_vis.barycentrics, vis.barycentrics[window])
    np.testing.assert_array_equal(cropped_vis.depth, vis.depth[window])
    np.testing.assert_array_equal(coverage_reference(scene, crop=crop), coverage_reference(scene)[window])
    for method in ("flat", "gouraud", "phong"):
        full = render_reference(scene, method=method)
        part = render_reference(scene, method=method, crop=crop)
        assert part.shape == (h, w, 3)
        np.testing.assert_array_equal(part, full[window])          # bit-identical, not just close
    assert (vis.triangle[window] >= 0).any()                       # the crops see some geometry


@pytest.mark.parametrize("crop", [(0, 0, 0, 4), (0, 0, 4, -1), (-1, 0, 4, 4), (60, 0, 5, 4), (0, 38, 4, 3),
                                  (0, 0, 4), (0.0, 0, 4, 4), (True, 0, 4, 4), "0,0,4,4"])
def test_crop_outside_the_image_or_empty_is_refused(crop):
    scene = _crop_scenes()["torus"]            # 64 x 40
    with pytest.raises(ValueError, match="crop"):
        render_reference(scene, crop=crop)
