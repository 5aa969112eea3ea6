"""The per-pixel outputs (docs/outputs.md) held to the float64 reference on every CPU device, and the Frame they
come in.

Triangle and mesh ids and masks must be the reference's except where float32 rounding flips which of two
triangles wins a pixel (counted: far under 0.1 % of the covered pixels); wherever the triangles agree, depth and
position must agree to float32 rounding and normals and barycentrics to 1e-5."""
from __future__ import annotations

import numpy as np
import pytest

import clshade
from clshade import Renderer
from clshade.errors import UsageError
from clshade.outputs import OUTPUTS
from clshade.constants import SUBPIXEL
from clshade.reference import render_reference_outputs
from clshade.reference.geometry import _prepare
from clshade.reference.raster import _to_window
from clshade.scene import Camera, Light
from scenes import THREE_LIGHTS, quad_mesh, scene_of, torus_scene

MAX_TIE_FRACTION = 1e-3
F32 = float(np.finfo(np.float32).eps)


def near_plane_scene():
    """A floor reaching behind the eye: the near plane clips its triangles, whose pieces keep the original
    triangle's barycentrics."""
    floor = quad_mesh(0.0, 4.0)
    return scene_of([floor], THREE_LIGHTS, width=48, height=40, eye=(0.0, -3.5, 0.6), target=(0.0, 0.0, 0.0),
                    near=0.05)


def far_scene(offset: float = 1e5):
    """The torus scene moved 1e5 from the origin, its camera beside it."""
    base = torus_scene(64)
    shift = np.eye(4)
    shift[:3, 3] = offset
    meshes = tuple(type(mesh)(**{**mesh.__dict__, "matrix": shift @ mesh.matrix}) for mesh in base.meshes)
    camera = Camera(tuple(np.add(base.camera.eye, offset)), tuple(np.add(base.camera.target, offset)),
                    base.camera.up, base.camera.fov_y, base.camera.near, base.camera.far)
    lights = tuple(Light(l.type, l.color, l.diffuse, l.specular,
                         tuple(np.add(l.position, offset)) if l.position is not None else None, l.direction,
                         l.attenuation) for l in base.lights)
    return type(base)(base.output, camera, meshes, lights, base.shading)


SCENES = {
    "torus": lambda: torus_scene(96),
    "default": lambda: clshade.default_scene(80, 60),
    "near-plane": near_plane_scene,
    "far-1e5": far_scene,
}
_REFERENCE: dict = {}


def reference(name: str, method: str) -> dict:
    """The reference's outputs, made once per scene and method for every device."""
    if (name, method) not in _REFERENCE:
        _REFERENCE[name, method] = render_reference_outputs(SCENES[name](), OUTPUTS, method=method)
    return _REFERENCE[name, method]


def ulps32(values: np.ndarray) -> np.ndarray:
    """One float32 ulp of each value's magnitude (its spacing there)."""
    return np.spacing(np.abs(values).astype(np.float32)).astype(np.float64)


def snapping_allowance(scene) -> np.ndarray:
    """(T,) per triangle: how far a barycentric may move when float32 snaps a vertex to the neighbouring grid
    point of the one float64 snaps it to (a coordinate within rounding of a half grid unit): one grid unit at
    each vertex, through the screen-space gradient (edge length over twice the area, in pixels) and the
    perspective weights' spread. Clipped and culled triangles get 0: an honest bound is not needed there."""
    tris = _prepare(scene)
    width, height = scene.output.width, scene.output.height
    in_front = (tris.clip[..., 3] > 0).all(axis=-1)
    clip = np.where(in_front[:, None, None], tris.clip, 1.0)
    xy, _, w = _to_window(clip.reshape(-1, 4), width, height)
    xy = xy.reshape(-1, 3, 2) / SUBPIXEL
    w = w.reshape(-1, 3)
    edges = np.roll(xy, -1, axis=1) - xy
    twice_area = np.abs(edges[:, 0, 0] * edges[:, 1, 1] - edges[:, 0, 1] * edges[:, 1, 0])
    longest = np.linalg.norm(edges, axis=-1).max(axis=-1)
    spread = (w.max(axis=-1) / w.min(axis=-1)) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        allowance = 3 * 2 * np.sqrt(2) / SUBPIXEL * longest / twice_area * spread
    return np.where(in_front & (twice_area > 0), allowance, 0.0), tris


def vertex_spread(values: np.ndarray) -> np.ndarray:
    """(T,) the largest distance between two of a triangle's vertex values (T, 3, k)."""
    return np.max([np.linalg.norm(values[:, i] - values[:, j], axis=-1) for i, j in ((0, 1), (1, 2), (2, 0))],
                  axis=0)


@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("name", SCENES)
def test_every_output_matches_the_reference(device, name, method):
    """Wherever the triangles agree: depth and position to float32 rounding, normals and barycentrics to 1e-5,
    except at pixels of triangles that float32 snaps differently from float64 by a grid unit (counted, at most
    2 % of the pixels on a torus of one-pixel triangles; none on larger ones), which are held to what one grid
    unit can move."""
    scene = SCENES[name]()
    frame = Renderer(scene, device=device).render(method=method, outputs=OUTPUTS)
    ref = reference(name, method)
    ids, ref_ids = frame["triangle_id"], ref["triangle_id"]
    covered = int(((ids >= 0) | (ref_ids >= 0)).sum())
    assert covered > 0.1 * ids.size
    same = ids == ref_ids
    assert (~same).sum() <= MAX_TIE_FRACTION * covered, f"{(~same).sum()} of {covered} pixels differ in triangle"
    assert np.array_equal(frame["mesh_id"][same], ref["mesh_id"][same])
    assert np.array_equal(frame["mask"][same], ref["mask"][same])

    hit = same & (ref_ids >= 0)
    allowance, tris = snapping_allowance(scene)
    t = ref_ids[hit]
    snap = allowance[t]
    reach = np.linalg.norm(tris.positions[t], axis=-1).max(axis=-1)   # the vertices' distance from the eye
    errors = {
        "barycentrics": (np.abs(frame["barycentrics"][hit] - ref["barycentrics"][hit]).max(axis=-1),
                         1e-5, snap),
        "depth": (np.abs(frame["depth"][hit] - ref["depth"][hit]), 8 * F32 * reach,
                  2 * snap * vertex_spread(tris.depths[t][..., None])),
        "position": (np.abs(frame["position"][hit].astype(np.float64) - ref["position"][hit]).max(axis=-1),
                     8 * F32 * reach + ulps32(np.abs(ref["position"][hit]).max(axis=-1)),
                     2 * snap * vertex_spread(tris.positions[t])),
        "normal": (np.abs(frame["normal"][hit] - ref["normal"][hit]).max(axis=-1), 1e-5,
                   8 * snap * vertex_spread(tris.normals[t])),
    }
    for output, (error, tolerance, snapped) in errors.items():
        beyond = error > tolerance
        assert beyond.sum() <= 0.02 * hit.sum(), f"{output}: {beyond.sum()} of {hit.sum()} pixels off"
        assert (error <= tolerance + snapped).all(), (output, float((error - tolerance - snapped).max()))


@pytest.mark.parametrize("name", SCENES)
def test_backgrounds_are_the_contracts(device, name):
    frame = Renderer(SCENES[name](), device=device).render(outputs=OUTPUTS)
    empty = frame["triangle_id"] < 0
    assert empty.any() and (~empty).any()
    assert np.array_equal(frame["mask"], ~empty)
    assert np.array_equal(frame["mesh_id"] < 0, empty) and (frame["mesh_id"][empty] == -1).all()
    assert np.isposinf(frame["depth"][empty]).all() and np.isfinite(frame["depth"][~empty]).all()
    for name3 in ("normal", "position", "barycentrics"):
        assert (frame[name3][empty] == 0).all()
    assert np.abs(np.linalg.norm(frame["normal"][~empty], axis=-1) - 1).max() <= 1e-6
    assert np.abs(frame["barycentrics"][~empty].sum(axis=-1) - 1).max() <= 1e-6
    assert frame["depth"][~empty].min() >= SCENES[name]().camera.near * (1 - 1e-6)


def test_flat_normals_are_face_normals_and_the_others_interpolated(device):
    renderer = Renderer(clshade.default_scene(128, 96), device=device)
    flat = renderer.render(method="flat", outputs=("normal", "triangle_id", "mesh_id"))
    phong = renderer.render(method="phong", outputs="normal")
    gouraud = renderer.render(method="gouraud", outputs="normal")
    ids = flat["triangle_id"]
    hit = ids >= 0
    first = {}   # one normal per triangle under flat shading
    for t, n in zip(ids[hit], flat["normal"][hit]):
        assert np.array_equal(first.setdefault(t, n), n)
    ring = flat["mesh_id"] == 0   # the torus, whose vertex normals differ from its face normals
    assert (phong["normal"] != flat["normal"]).any(axis=-1)[ring].mean() > 0.9
    assert np.array_equal(phong["normal"], gouraud["normal"])


def test_position_stays_accurate_far_from_the_origin(device):
    """At 1e5 a float32 world position can be no better than its rounding (2^-7 there): the eye-relative point
    plus the eye's float32 and low parts lands within half of that and the eye-relative point's own error of the
    reference's point, and the same scene at the origin, moved there, agrees to one rounding."""
    frame = Renderer(far_scene(), device=device).render(outputs=("position", "triangle_id"))
    ref = reference("far-1e5", "phong")
    same = (frame["triangle_id"] == ref["triangle_id"]) & (frame["triangle_id"] >= 0)
    error = np.abs(frame["position"][same].astype(np.float64) - ref["position"][same])
    assert (error <= 0.5 * ulps32(ref["position"][same]) + 1e-5).all(), error.max()
    near_frame = Renderer(far_scene(0.0), device=device).render(outputs=("position", "triangle_id"))
    same &= near_frame["triangle_id"] == frame["triangle_id"]
    moved = frame["position"][same].astype(np.float64) - 1e5
    assert np.abs(moved - near_frame["position"][same]).max() <= float(np.spacing(np.float32(1e5)))


def test_outputs_come_from_the_colours_fragment(device):
    """Asking for outputs changes no colour: the colour with every output is the colour alone, bit for bit,
    for each method and either dtype."""
    renderer = Renderer(torus_scene(96), device=device)
    for method in ("flat", "gouraud", "phong"):
        for dtype in (np.float32, np.uint8):
            alone = renderer.render(method=method, dtype=dtype)
            frame = renderer.render(method=method, dtype=dtype, outputs=OUTPUTS)
            assert frame["color"].dtype == np.dtype(dtype)
            assert np.array_equal(frame["color"], alone)
            assert np.array_equal(frame["triangle_id"], renderer.triangle_ids(method=method))


def test_each_output_alone_is_the_same_as_among_all(device):
    renderer = Renderer(clshade.default_scene(64, 48), device=device)
    every = renderer.render(outputs=OUTPUTS[1:])
    for name in OUTPUTS[1:]:
        alone = renderer.render(outputs=(name,))
        assert list(alone) == [name]
        assert np.array_equal(alone[name], every[name])


def test_frame_is_a_read_only_mapping_of_what_was_asked(device):
    renderer = Renderer(clshade.default_scene(32, 24), device=device)
    frame = renderer.render(outputs=("mask", "depth", "depth"))
    assert list(frame) == ["depth", "mask"] and len(frame) == 2
    assert frame.depth is frame["depth"] and frame["depth"].shape == (24, 32) and frame.mask.dtype == bool
    with pytest.raises(TypeError):
        frame["depth"] = None
    with pytest.raises(KeyError, match="this frame holds depth, mask"):
        frame["normal"]
    with pytest.raises(AttributeError):
        frame.color
    assert isinstance(renderer.render(), np.ndarray)
    dtypes = {name: array.dtype for name, array in renderer.render(outputs=OUTPUTS).items()}
    assert dtypes == {"color": np.float32, "depth": np.float32, "normal": np.float32, "position": np.float32,
                      "triangle_id": np.int32, "mesh_id": np.int32, "barycentrics": np.float32, "mask": bool}


@pytest.mark.parametrize("outputs, message", [
    (("depth", "normals"), "unknown output 'normals'; the outputs are color, depth, normal"),
    ((), "name at least one of"),
    (3, "expected a sequence of names"),
])
def test_bad_outputs_are_usage_errors(outputs, message):
    with pytest.raises(UsageError, match=message):
        clshade.render(clshade.default_scene(16, 16), outputs=outputs)
