"""Frames at the size limit, and vertex and triangle indices above 2^24 (issue 19).

A float32 holds every integer only up to 2^24, so an index or a pixel offset that passes through a float (or a
24-bit field) goes wrong only past it; and a frame near the scene file's limit of 2^26 pixels (16379 x 4097 here)
has offsets, tile numbers and row pitches that no small test reaches.

The big frame is drawn once per device in 8-bit colour and in triangle ids (about 0.5 GiB of images on the
device and as much on the host; float32 colour would take 1.5 GiB more) and checked at 64 x 64 crops, corners
(the last row and column among them), the centre (across tile borders) and silhouettes, against the reference's
`render_reference(crop=...)` and against a Renderer that draws only that crop, which must give the same bits.

Indices above 2^24 are checked by meshes whose used vertices, or whose drawn triangles, all lie above 2^24, each
next to a decoy (an unused vertex elsewhere; a degenerate triangle) where rounding an odd index to a float32 would
land: their frames must be those of the same mesh without the 2^24 unused vertices or empty triangles, bit for
bit, ids shifted by 2^24, and those frames the reference's.
"""
from __future__ import annotations

import time
from functools import lru_cache

import numpy as np

from clshade import Renderer
from clshade.device import ComputeDevice
from clshade.meshes import make_mesh
from clshade.procedural import bumpy_plane, grid_faces, torus, uv_sphere
from clshade.reference import render_reference_frame
from clshade.scene import Material, Mesh
from clshade.scene import MAX_PIXELS, MAX_SIDE
from clshade.constants import TILE_H, TILE_W
from tests.matching import MAX_ABS, MAX_TIE_FRACTION, assert_matches_reference, match_frames
from tests.scenes import THREE_LIGHTS, scene_of

# 2^26 - 4101 pixels, the most below the limit with a partial last tile column (27 px) and row (1 px) and padded
# rows (colour rows are whole runs of 8 pixels): row offsets are then no round numbers, and pass 2^24 at row 1025
WIDTH, HEIGHT = MAX_SIDE - 5, MAX_PIXELS // MAX_SIDE + 1
CROP = 64
BIG_CROPS = {   # name: top left corner; the silhouettes' were found on the frame, and the test checks them
    "top left": (0, 0),
    "top right": (WIDTH - CROP, 0),
    "bottom left": (0, HEIGHT - CROP),
    "bottom right": (WIDTH - CROP, HEIGHT - CROP),
    "centre": (WIDTH // 2 - CROP // 2, HEIGHT // 2 - CROP // 2),   # across a corner of four tiles
    "torus left edge": (6040, 2016),
    "torus top": (8160, 400),                                      # across tile borders too
    "sphere left edge": (11131, 1773),                             # off the tile grid
    "sphere bottom": (12371, 2491),
}


def _matrix(linear=np.eye(3), offset=(0.0, 0.0, 0.0)) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, :3], matrix[:3, 3] = linear, offset
    return matrix


def _rotation_x(degrees: float) -> np.ndarray:
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@lru_cache(maxsize=1)
def big_scene():
    """A bumpy wall filling the whole 4:1 view (so every crop, the corners too, shows triangles), a tilted torus
    in the middle and a sphere to its right."""
    wall = make_mesh("wall", *bumpy_plane(48, 2.0, 6.0, 0.05), material=Material(kd=(0.5, 0.6, 0.4)),
                     matrix=_matrix(np.diag([8.5, 2.3, 1.0]) @ _rotation_x(90.0), (0.0, 0.0, -1.0)))
    ring = make_mesh("torus", *torus(48, 24), material=Material(kd=(0.7, 0.3, 0.2), ks=(0.5, 0.5, 0.5),
                                                                 shininess=24.0),
                     matrix=_matrix(_rotation_x(60.0)))
    ball = make_mesh("sphere", *uv_sphere(24, 48, 0.6), material=Material(kd=(0.2, 0.5, 0.8)),
                     matrix=_matrix(offset=(2.6, 0.3, 0.2)))
    return scene_of([wall, ring, ball], THREE_LIGHTS, width=WIDTH, height=HEIGHT, fov_y=50.0,
                    background=(0.1, 0.1, 0.1))


@lru_cache(maxsize=None)
def big_reference(x0: int, y0: int):
    image, visibility = render_reference_frame(big_scene(), crop=(x0, y0, CROP, CROP))
    return image, visibility.triangle


def _window(frame: np.ndarray, x0: int, y0: int) -> np.ndarray:
    return frame[y0:y0 + CROP, x0:x0 + CROP].copy()


def test_a_frame_of_2_to_the_26_pixels_is_the_references_at_its_corners_centre_and_edges(device):
    scene = big_scene()
    assert MAX_PIXELS - 2 ** 13 < WIDTH * HEIGHT <= MAX_PIXELS and WIDTH % TILE_W and HEIGHT % TILE_H and WIDTH % 8
    compute = ComputeDevice(device)
    renderer = Renderer(scene, device=compute)
    start = time.perf_counter()
    colour = renderer.render(dtype=np.uint8)
    colours = {name: _window(colour, *corner) for name, corner in BIG_CROPS.items()}
    del colour
    ids = renderer.triangle_ids()
    id_crops = {name: _window(ids, *corner) for name, corner in BIG_CROPS.items()}
    del ids, renderer
    seconds = time.perf_counter() - start
    print(f"{device.name}: the 2^26-pixel frame in 8-bit colour and in ids took {seconds:.1f} s")

    n_tris = [len(mesh.faces) for mesh in scene.meshes]
    for name, (x0, y0) in BIG_CROPS.items():
        reference, reference_ids = big_reference(x0, y0)
        # the big frame's own pixels: the reference's triangles, and its colour to within the 8-bit rounding
        big_ids, big_colour = id_crops[name], colours[name]
        same = big_ids == reference_ids
        covered = int(((big_ids >= 0) | (reference_ids >= 0)).sum())
        other = int((~same).sum())
        assert other <= MAX_TIE_FRACTION * covered, f"{name}: {other} of {covered} pixels show another triangle"
        # the kernels' float32 colour is within MAX_ABS of the reference; 8-bit rounding may then go either way
        quantized = np.clip(np.rint(reference * 255.0), 0, 255)
        steps = np.abs(big_colour.astype(np.int64) - quantized)[same]
        assert steps.max() <= 1, f"{name}: 8-bit values {steps.max()} steps from the reference's"
        # a renderer of only this crop draws the same bits, and its float32 colour is the reference's
        cropped = Renderer(scene, device=compute, crop=(x0, y0, CROP, CROP))
        np.testing.assert_array_equal(cropped.render(dtype=np.uint8), big_colour, err_msg=name)
        np.testing.assert_array_equal(cropped.triangle_ids(), big_ids, err_msg=name)
        result = match_frames(cropped.render(), big_ids, reference, reference_ids)
        assert result.id_mismatches <= MAX_TIE_FRACTION * covered and result.max_abs <= MAX_ABS, (name, result)
        # what the crop was chosen to show: the wall everywhere, and the torus or sphere at their silhouettes
        meshes = set(np.searchsorted(np.cumsum(n_tris), big_ids[big_ids >= 0], side="right").tolist())
        wanted = {0, 1} if name.startswith("torus") else {0, 2} if name.startswith("sphere") else {0}
        assert wanted <= meshes, (name, meshes)


# -- indices above 2^24 ------------------------------------------------------------------------------------------

ABOVE = 2 ** 24


def _grid(interleave_decoys: bool = False) -> Mesh:
    """A bumpy 4 x 4-vertex patch (18 triangles) filling most of a small view; with interleave_decoys, each
    triangle comes after a degenerate one made of its neighbours' vertices, so that it has an odd index."""
    s = np.linspace(-0.8, 0.8, 4)
    x, y = (axis.ravel() for axis in np.meshgrid(s, s, indexing="xy"))
    positions = np.stack([x, y, 0.15 * np.sin(3.0 * x) * np.cos(2.0 * y)], axis=1)
    faces = grid_faces(4, 4, wrap_cols=False, wrap_rows=False)[:, [0, 2, 1]]
    if interleave_decoys:
        decoys = np.stack([faces[:, 1], faces[:, 1], faces[:, 2]], axis=1)
        faces = np.stack([decoys, faces], axis=1).reshape(-1, 3)
    return make_mesh("patch", positions, faces, material=Material(kd=(0.7, 0.4, 0.3), ks=(0.6, 0.6, 0.6)))


def _ball() -> Mesh:
    return make_mesh("ball", *uv_sphere(8, 16, 0.3), material=Material(kd=(0.2, 0.5, 0.8)),
                     matrix=_matrix(offset=(0.4, 0.3, 0.3)))


def _index_scene(patch: Mesh):
    return scene_of([patch, _ball()], THREE_LIGHTS, width=48, height=48, eye=(0.2, 0.3, 2.5))


def _assert_same_frames(big: Renderer, small: Renderer, methods, id_offset: int = 0) -> None:
    for method in methods:
        np.testing.assert_array_equal(big.render(method=method), small.render(method=method), err_msg=method)
    ids = small.triangle_ids()
    np.testing.assert_array_equal(big.triangle_ids(), np.where(ids >= 0, ids + id_offset, -1))


def test_vertex_indices_above_2_to_the_24_read_their_own_vertices(device):
    # The patch's 16 vertices at the odd indices 2^24 + 1, 2^24 + 3, ... of a mesh of 2^24 + 64 (float32 rounds
    # each of them to an even neighbour), each even one a decoy: elsewhere in the view, with another normal. The
    # other 2^24 lie unused at the origin (used_bounds, and so the recentring, leaves them out). The sphere after
    # it in the scene has joined indices above 2^24 too. The mesh is built here rather than by make_mesh, whose
    # checks and normals of 2^24 rows took 8 s; the used rows are make_mesh's for the patch alone. The Renderer's
    # own upload of 2^24 vertices takes 4-6 s, and each frame's transform of them about 0.5 s.
    small = _grid()
    used = ABOVE + 1 + 2 * np.arange(len(small.positions))
    positions = np.zeros((ABOVE + 64, 3))
    normals = np.zeros((ABOVE + 64, 3))
    positions[used], normals[used] = small.positions, small.vertex_normals
    rng = np.random.default_rng(24)
    positions[used - 1] = rng.uniform(-0.8, 0.8, (len(used), 3))
    decoy_normals = rng.normal(size=(len(used), 3))
    normals[used - 1] = decoy_normals / np.linalg.norm(decoy_normals, axis=1, keepdims=True)
    far = Mesh("patch", positions, used[small.faces], normals, small.face_normals, material=small.material)
    del positions, normals
    compute = ComputeDevice(device)
    big = Renderer(_index_scene(far), device=compute)
    del far
    compact = Renderer(_index_scene(small), device=compute)
    # Phong reads each pixel's three vertices by index; Gouraud, which lights all 2^24 + 64 vertices each frame
    # (2 s a frame here), is left out for time
    _assert_same_frames(big, compact, ("phong",))
    del big
    assert_matches_reference(compact, method="phong")
    # both meshes show
    ids = compact.triangle_ids()
    assert (ids[ids >= 0] < len(small.faces)).any() and (ids >= len(small.faces)).any()


def test_triangle_ids_above_2_to_the_24_shade_their_own_triangles(device):
    # 2^24 empty triangles (vertex 0 three times: no area, so setup drops them) before the patch, whose triangles
    # then have the odd ids 2^24 + 1, 2^24 + 3, ..., each after a degenerate decoy that float32 would round it to;
    # the sphere comes after. Flat shading reads each drawn triangle's colour by its id, Phong its vertices. The
    # Renderer's upload of 2^24 triangles takes 4-8 s here (used_bounds sorts their 3 x 2^24 indices), a frame
    # 0.5 s, and the device holds about 3 GiB of per-triangle buffers.
    small = _grid(interleave_decoys=True)
    faces = np.zeros((ABOVE + len(small.faces), 3), dtype=np.int64)
    faces[ABOVE:] = small.faces
    face_normals = np.zeros((len(faces), 3))
    face_normals[ABOVE:] = small.face_normals
    empty_first = Mesh("patch", small.positions, faces, small.vertex_normals, face_normals, material=small.material)
    del faces, face_normals
    compute = ComputeDevice(device)
    big = Renderer(_index_scene(empty_first), device=compute)
    del empty_first
    compact = Renderer(_index_scene(small), device=compute)
    _assert_same_frames(big, compact, ("flat", "phong"), id_offset=ABOVE)
    del big
    for method in ("flat", "phong"):
        assert_matches_reference(compact, method=method)
    ids = compact.triangle_ids()
    patch_ids = ids[(ids >= 0) & (ids < len(small.faces))]
    assert len(patch_ids) and (patch_ids % 2 == 1).all()   # only the real triangles show, never a decoy
