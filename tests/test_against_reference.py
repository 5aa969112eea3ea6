"""The kernels against the independent float64 reference renderer, for every method x model and the three
kinds of normals: the same triangle at every pixel and the same colour there (tests/matching.py)."""
import pytest

from clshade import Renderer, compare
from clshade.meshes import make_mesh
from clshade.procedural import uv_sphere
from clshade.scene import Material
from tests.matching import assert_matches_reference
from tests.scenes import THREE_LIGHTS, scene_of, torus_scene


@pytest.fixture(scope="module")
def scene():
    return torus_scene(160)


@pytest.mark.parametrize("model", ["phong", "blinn-phong"])
@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
def test_every_method_and_model_matches_the_reference(device, scene, method, model):
    assert_matches_reference(Renderer(scene, device=device), method=method, model=model)


def test_unrenormalized_normals_match_the_reference(device, scene):
    assert_matches_reference(Renderer(scene, device=device), renormalize=False)


def sphere(normals: str, vertex_normals=None):
    positions, faces = uv_sphere(12, 24)
    return make_mesh("sphere", positions, faces, normals=normals, vertex_normals=vertex_normals,
                     material=Material(kd=(0.7, 0.7, 0.7), ks=(0.6, 0.6, 0.6), shininess=20.0))


def test_face_vertex_and_file_normals(device):
    positions, _ = uv_sphere(12, 24)
    images = {}
    for label, mesh in [("vertex", sphere("vertex")), ("face", sphere("face")),
                        ("file", sphere("file", positions)), ("inward", sphere("file", -positions))]:
        scene = scene_of([mesh], THREE_LIGHTS, width=96, height=96, method="phong")
        renderer = Renderer(scene, device=device)
        images[label] = renderer.render()
        assert_matches_reference(renderer)
    # a sphere's exact normals are its positions: "file" with them is the smooth image, "face" is faceted
    assert compare(images["vertex"], images["file"]).ssim > 0.99
    assert compare(images["vertex"], images["face"]).ssim < 0.99
    # normals pointing inward turn every diffuse and specular term off: only ambient is left
    assert images["inward"].mean() < 0.5 * images["file"].mean()
