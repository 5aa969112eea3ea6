"""Raster rules through the whole pipeline: orientation, depth order, culling, near-plane clipping,
determinism, and agreement between devices."""
import numpy as np
import pytest

from clshade import Renderer, compare
from clshade.meshes import make_mesh
from clshade.scene import Light, Material
from tests.conftest import CPU_DEVICES
from tests.matching import assert_matches_reference
from tests.scenes import quad_mesh, scene_of, torus_scene

AMBIENT = [Light("ambient", color=(1.0, 1.0, 1.0))]   # a pixel's colour is then its material's ka


def coloured(ka):
    return Material(ka=ka, kd=(0, 0, 0), ks=(0, 0, 0))


def test_row_zero_is_the_top_and_column_zero_the_left(device):
    # a triangle in NDC's upper-left quadrant (x < 0, y > 0), at z = 0 in front of a camera at z = 3
    tri = make_mesh("tri", [[-1.5, 0.2, 0.0], [-0.2, 0.2, 0.0], [-1.5, 1.5, 0.0]], [[0, 1, 2]],
                    material=coloured((1.0, 0.0, 0.0)))
    image = Renderer(scene_of([tri], AMBIENT, width=40, height=30), device=device).render()
    covered = np.argwhere(image[:, :, 0] > 0.5)
    assert len(covered) > 0
    assert covered[:, 0].max() < 15 and covered[:, 1].max() < 20   # rows in the top half, columns in the left


@pytest.mark.parametrize("near_first", [True, False])
def test_nearer_mesh_wins_whatever_the_file_order(device, near_first):
    near = quad_mesh(z=0.5, material=coloured((0.0, 1.0, 0.0)), name="near")
    far = quad_mesh(z=-0.5, size=2.0, material=coloured((1.0, 0.0, 0.0)), name="far")
    meshes = [near, far] if near_first else [far, near]
    image = Renderer(scene_of(meshes, AMBIENT), device=device).render()
    np.testing.assert_array_equal(image[16, 16], [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(image[16, 1], [1.0, 0.0, 0.0])   # only the larger far quad reaches here


def test_exact_depth_ties_go_to_the_lower_triangle_index(device):
    first = quad_mesh(material=coloured((0.0, 0.0, 1.0)), name="first")
    second = quad_mesh(material=coloured((1.0, 1.0, 0.0)), name="second")
    image = Renderer(scene_of([first, second], AMBIENT), device=device).render()
    covered = image.sum(axis=2) > 0
    assert covered.sum() > 100
    assert np.all(image[covered] == np.float32([0.0, 0.0, 1.0]))


@pytest.mark.parametrize("back_first", [True, False])
def test_a_back_face_nearer_than_the_front_faces_shows(device, back_first):
    # A tile's front faces are drawn first, and what they hide is skipped: the far quad fills every tile, and the
    # clockwise quad in front of it is a back face that is not hidden.
    near_back = quad_mesh(z=0.5, material=coloured((0.0, 1.0, 0.0)), clockwise=True, name="near")
    far_front = quad_mesh(z=-0.5, size=3.0, material=coloured((1.0, 0.0, 0.0)), name="far")
    meshes = [near_back, far_front] if back_first else [far_front, near_back]
    image = Renderer(scene_of(meshes, AMBIENT), device=device).render()
    np.testing.assert_array_equal(image[16, 16], [0.0, 1.0, 0.0])
    np.testing.assert_array_equal(image[1, 1], [1.0, 0.0, 0.0])


def test_a_back_face_at_the_front_faces_depth_wins_its_tie(device):
    # Both quads fill the frame at one depth. The back face's triangles are the front face's with the last two
    # vertices swapped, which is how setup orders a front face's screen triangle: the two take the same
    # arithmetic, so their depths tie exactly. Listed after the front faces, the back face lies at exactly the
    # farthest depth they leave: it is not hidden behind them, and wins every pixel by its lower triangle index.
    front = quad_mesh(size=2.0, material=coloured((1.0, 1.0, 0.0)), name="front")
    back = make_mesh("back", front.positions, front.faces[:, [0, 2, 1]], material=coloured((0.0, 0.0, 1.0)))
    image = Renderer(scene_of([back, front], AMBIENT), device=device).render()
    assert np.all(image == np.float32([0.0, 0.0, 1.0]))


@pytest.mark.parametrize("clockwise", [False, True])
def test_back_faces_are_culled_only_when_asked(device, clockwise):
    mesh = quad_mesh(material=coloured((1.0, 1.0, 1.0)), clockwise=clockwise)
    kept = Renderer(scene_of([mesh], AMBIENT, cull="none"), device=device).render()
    culled = Renderer(scene_of([mesh], AMBIENT, cull="back"), device=device).render()
    assert kept[16, 16, 0] == 1.0
    assert culled[16, 16, 0] == (0.0 if clockwise else 1.0)


def test_a_triangle_crossing_the_near_plane_is_clipped_not_dropped(device):
    # a floor under the camera running from behind the eye to far in front of it
    floor = make_mesh("floor", [[-5.0, -1.0, 10.0], [5.0, -1.0, 10.0], [0.0, -1.0, -20.0]], [[0, 1, 2]],
                      material=Material(kd=(0.6, 0.6, 0.6)))
    lights = [Light("directional", direction=(0.2, 1.0, 0.3)), Light("ambient", color=(0.1, 0.1, 0.1))]
    scene = scene_of([floor], lights, width=48, height=48, eye=(0.0, 0.0, 3.0), target=(0.0, -0.3, 0.0),
                     near=0.5, fov_y=70.0)
    renderer = Renderer(scene, device=device)
    covered = renderer.triangle_ids() >= 0
    assert covered[-1].all(), "the bottom row sees the floor right in front of the near plane"
    assert_matches_reference(renderer)


def test_same_scene_same_bits(device):
    scene = torus_scene(96)
    first = Renderer(scene, device=device).render()
    renderer = Renderer(scene, device=device)
    renderer.render()
    assert np.array_equal(first, renderer.render())


@pytest.mark.skipif(len(CPU_DEVICES) < 2, reason="needs two OpenCL CPU devices (CI installs Debian's PoCL)")
def test_devices_agree_within_float32_rounding():
    scene = torus_scene(96)
    images = [Renderer(scene, device=info).render() for info in CPU_DEVICES]
    for other in images[1:]:
        differs = np.abs(images[0] - other).max(axis=2) > 1e-4
        assert differs.mean() < 0.002     # edge pixels may flip where a centre sits within rounding of an edge
        assert compare(images[0], other).ssim > 0.9995


@pytest.mark.parametrize("name", ["uv_sphere", "torus", "torus_knot"])
def test_procedural_meshes_face_outward(name):
    from clshade import procedural
    positions, faces = getattr(procedural, name)()
    a, b, c = (positions[faces[:, k]] for k in range(3))
    assert np.einsum("ij,ij->i", a, np.cross(b, c)).sum() > 0   # positive enclosed volume: counter-clockwise
