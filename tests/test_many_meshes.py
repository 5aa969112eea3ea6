"""A scene of many meshes, each with its own material and model matrix, held to the float64 reference
(tests/matching.py: the same triangle at every pixel, the same colour there): a mirroring matrix (negative
determinant: the winding on screen flips, so cull "back" drops the other side), a non-uniform scale (normals by
the inverse transpose), rotations and translations; a closed mesh, an open one (a hemisphere, seen partly from
inside) and a non-manifold one (three fins on one edge); a floor that runs under the camera and a camera whose
near plane cuts through a mesh. Triangle ids are numbered across meshes in scene order."""
import numpy as np
import pytest
import trimesh

from clshade import Renderer
from clshade.device import ComputeDevice
from clshade.meshes import make_mesh
from clshade.procedural import grid_faces, uv_sphere
from clshade.scene import Material
from tests.matching import MAX_ABS, MAX_TIE_FRACTION, assert_matches_reference, reference_frame
from tests.scenes import THREE_LIGHTS, scene_of

WIDTH, HEIGHT = 112, 88
EYE = (0.3, 1.0, 3.0)
TARGET = (0.0, 0.0, -0.1)


def rotation(axis: str, degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    matrix = np.eye(4)
    matrix[i, i], matrix[i, j], matrix[j, i], matrix[j, j] = c, -s, s, c
    return matrix


def translation(x: float, y: float, z: float) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = x, y, z
    return matrix


def scaling(x: float, y: float, z: float) -> np.ndarray:
    return np.diag([x, y, z, 1.0])


# the ellipsoid's model matrix: a non-uniform scale under a rotation, so that the inverse transpose differs from
# the matrix itself and from its inverse (the normal matrix transposed)
STRETCH = translation(0.15, -0.1, 0.45) @ rotation("z", 35.0) @ scaling(1.8, 0.55, 0.9)


def hemisphere():
    """The upper half of a sphere, open at its rim: from below one sees its inside (back faces)."""
    positions, faces = uv_sphere(8, 16, 0.42)
    upper = positions[faces].mean(axis=1)[:, 1] > 0.0
    return positions, faces[upper]


def fins():
    """Three quads (two triangles each) around one shared edge along y: a non-manifold edge of six triangles."""
    positions = [[0.0, -0.4, 0.0], [0.0, 0.4, 0.0]]
    faces = []
    for k, angle in enumerate(np.radians([0.0, 120.0, 240.0])):
        out = 0.5 * np.array([np.cos(angle), 0.0, -np.sin(angle)])
        positions += [list(out + [0.0, -0.4, 0.0]), list(out + [0.0, 0.4, 0.0])]
        a, b = 2 + 2 * k, 3 + 2 * k
        faces += [[0, a, b], [0, b, 1]]
    return np.array(positions), np.array(faces)


def floor():
    """A floor under everything that runs from behind the meshes to behind the camera: the near plane clips it."""
    rows, cols = 5, 4
    x, z = np.meshgrid(np.linspace(-3.0, 3.0, cols), np.linspace(-3.0, 6.0, rows))
    positions = np.stack([x.ravel(), np.full(x.size, -0.75), z.ravel()], axis=1)
    return positions, grid_faces(rows, cols, wrap_cols=False, wrap_rows=False)


def meshes(stretch_normals: str = "inverse transpose"):
    """The scene's meshes, in order. stretch_normals: "inverse transpose" (right), or for checking that the
    scene shows a wrong normal matrix, "matrix" (normals by the model matrix itself) or "transposed" (by the
    inverse transpose transposed, M^-1), emulated by handing the ellipsoid the object-space normals that the
    inverse transpose turns into the wrong world normals."""
    cone = trimesh.creation.cone(radius=0.32, height=0.75, sections=16)
    ellipsoid = uv_sphere(8, 16, 0.4)
    normals = {}
    if stretch_normals != "inverse transpose":
        linear = STRETCH[:3, :3]
        wrong = linear if stretch_normals == "matrix" else np.linalg.inv(linear)
        # world normal = M^-T n_file, and it should come out as wrong @ n
        n = make_mesh("e", *ellipsoid).vertex_normals
        normals = dict(normals="file", vertex_normals=n @ (linear.T @ wrong).T)
    return [
        make_mesh("ball", *uv_sphere(8, 16, 0.45), matrix=translation(-0.95, 0.3, -0.3) @ rotation("y", 40.0),
                  material=Material(ka=(0.25, 0.1, 0.05), kd=(0.85, 0.25, 0.2), ks=(0.7, 0.7, 0.7),
                                    shininess=18.0, blinn_shininess=70.0)),
        # a mirror along the cone's axis under a rotation: determinant -1
        make_mesh("mirrored cone", cone.vertices, cone.faces,
                  matrix=translation(0.95, 0.35, -0.2) @ rotation("z", 25.0) @ rotation("x", -70.0)
                  @ scaling(1.0, 1.0, -1.0),
                  material=Material(ka=(0.05, 0.15, 0.2), kd=(0.3, 0.5, 0.9), ks=(0.4, 0.4, 0.4),
                                    shininess=8.0, blinn_shininess=20.0)),
        make_mesh("ellipsoid", *ellipsoid, matrix=STRETCH, **normals,
                  material=Material(ka=(0.05, 0.1, 0.15), kd=(0.2, 0.6, 0.85), ks=(0.9, 0.9, 0.9),
                                    shininess=40.0, blinn_shininess=150.0)),
        make_mesh("open hemisphere", *hemisphere(),
                  matrix=translation(-0.2, 0.75, -0.8) @ rotation("x", -125.0),
                  material=Material(ka=(0.2, 0.2, 0.05), kd=(0.9, 0.8, 0.3), ks=(0.3, 0.3, 0.3),
                                    shininess=6.0, blinn_shininess=10.0)),
        make_mesh("non-manifold fins", *fins(), matrix=translation(-0.45, -0.35, 0.6) @ rotation("y", 20.0),
                  material=Material(ka=(0.1, 0.2, 0.1), kd=(0.5, 0.9, 0.4), ks=(0.2, 0.2, 0.2),
                                    shininess=3.0, blinn_shininess=30.0)),
        make_mesh("floor", *floor(), material=Material(ka=(0.15, 0.15, 0.15), kd=(0.6, 0.6, 0.55),
                                                        ks=(0.5, 0.5, 0.5), shininess=60.0)),
    ]


_MESHES = {}
_COMPUTE = {}


def renderer(scene, device) -> Renderer:
    """A Renderer on one ComputeDevice per device for the whole module: the programs each frame's options need
    are built once (that, not drawing, is most of a small frame's time)."""
    if device.index not in _COMPUTE:
        _COMPUTE[device.index] = ComputeDevice(device)
    return Renderer(scene, device=_COMPUTE[device.index])


def many_mesh_scene(near: float = 0.3, order=None, stretch_normals: str = "inverse transpose", **shading):
    if stretch_normals not in _MESHES:
        _MESHES[stretch_normals] = meshes(stretch_normals)
    chosen = _MESHES[stretch_normals]
    if order is not None:
        chosen = [chosen[k] for k in order]
    return scene_of(chosen, THREE_LIGHTS, width=WIDTH, height=HEIGHT, eye=EYE, target=TARGET, fov_y=50.0,
                    near=near, background=(0.05, 0.05, 0.1), **shading)


# the near plane through the ellipsoid's centre, as seen along the view direction: it cuts the mesh in half
_VIEW = np.subtract(TARGET, EYE) / np.linalg.norm(np.subtract(TARGET, EYE))
CUTTING_NEAR = float(np.dot(STRETCH[:3, 3] - np.array(EYE), _VIEW))


def first_ids(scene) -> np.ndarray:
    """Each mesh's first triangle id: ids are numbered across meshes in scene order."""
    return np.cumsum([0] + [len(mesh.faces) for mesh in scene.meshes])


@pytest.mark.parametrize("cull", ["none", "back"])
@pytest.mark.parametrize("method, model", [("flat", "phong"), ("flat", "blinn-phong"), ("gouraud", "phong"),
                                           ("gouraud", "blinn-phong"), ("phong", "phong"),
                                           ("phong", "blinn-phong")])
def test_many_meshes_match_the_reference(device, method, model, cull):
    scene = many_mesh_scene()
    frames = renderer(scene, device)
    assert_matches_reference(frames, method=method, model=model, cull=cull)
    if method == "phong" and model == "phong":
        # every mesh shows (with either cull), so each of them was held to the reference
        ids = frames.triangle_ids(cull=cull)
        seen = np.unique(np.searchsorted(first_ids(scene), ids[ids >= 0], side="right") - 1)
        assert seen.tolist() == list(range(len(scene.meshes)))


@pytest.mark.parametrize("cull", ["none", "back"])
@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
def test_a_near_plane_through_a_mesh_matches_the_reference(device, method, cull):
    """The near plane cuts the ellipsoid in half (and the floor): the cut shows its inside with cull "none",
    and what lies behind it with cull "back"."""
    scene = many_mesh_scene(near=CUTTING_NEAR)
    frames = renderer(scene, device)
    assert_matches_reference(frames, method=method, model="blinn-phong", cull=cull)
    ids = frames.triangle_ids(cull=cull)
    whole = renderer(many_mesh_scene(), device).triangle_ids(cull=cull)
    low, high = first_ids(scene)[2:4]
    # the cut takes away the ellipsoid's nearer half: where it showed, other triangles show now
    assert ((ids != whole) & (whole >= low) & (whole < high)).sum() > 100


def test_triangle_ids_are_numbered_across_meshes_in_scene_order(device):
    """The same meshes in another order: each pixel shows the same mesh's same triangle, numbered from that
    mesh's first id in the new order (exact depth ties between meshes, which the order would decide, are
    counted, and as rare as the reference comparison allows)."""
    order = [5, 3, 0, 4, 2, 1]
    scene, shuffled = many_mesh_scene(), many_mesh_scene(order=order)
    ids = renderer(scene, device).triangle_ids()
    moved = renderer(shuffled, device).triangle_ids()
    start, new_start = first_ids(scene), first_ids(shuffled)
    # an id in the shuffled scene as (original mesh, triangle within it), and the same for the original
    new_mesh = np.searchsorted(new_start, moved, side="right") - 1
    as_original = np.where(moved >= 0, start[np.array(order)[new_mesh]] + moved - new_start[new_mesh], -1)
    covered = (ids >= 0).sum()
    assert covered > 0.5 * ids.size
    assert (as_original != ids).sum() <= MAX_TIE_FRACTION * covered
    assert set(np.unique(new_mesh[moved >= 0])) == set(range(len(order)))


@pytest.mark.parametrize("wrong", ["matrix", "transposed"])
def test_the_scene_shows_a_wrong_normal_matrix(wrong):
    """The reference alone: with the ellipsoid's normals by the model matrix, or by the inverse transpose
    transposed, instead of the inverse transpose, its lit pixels change by far more than the colour bar
    (MAX_ABS) that the kernels are held to, so test_many_meshes_match_the_reference fails on such a fault."""
    right = many_mesh_scene(method="phong")
    faulty = many_mesh_scene(stretch_normals=wrong, method="phong")
    image, ids = reference_frame(right)
    faulty_image, faulty_ids = reference_frame(faulty)
    np.testing.assert_array_equal(ids, faulty_ids)
    ellipsoid = (ids >= first_ids(right)[2]) & (ids < first_ids(right)[3])
    assert ellipsoid.sum() > 300
    difference = np.abs(image - faulty_image).max(axis=-1)
    assert difference[~ellipsoid].max() == 0.0
    assert difference[ellipsoid].max() > 0.1
    assert (difference[ellipsoid] > 10 * MAX_ABS).mean() > 0.2
