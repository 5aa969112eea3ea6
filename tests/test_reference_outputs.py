"""The float64 reference renderer's camera forms (OpenCV, orthographic) and its per-pixel outputs
(`render_reference_outputs`), against the contract's definitions computed here from scratch. No OpenCL."""
from __future__ import annotations

import numpy as np
import pytest

from clshade import Camera
from clshade.errors import UsageError
from clshade.meshes import make_mesh
from clshade.reference import OUTPUTS, render_reference, render_reference_outputs
from clshade.scene import Light, Material, Output, Scene, Shading

W, H = 64, 48
LIGHTS = (
    Light("ambient", color=(0.1, 0.1, 0.1)),
    Light("point", position=(1.0, 2.0, 3.0), diffuse=(0.8, 0.7, 0.6), specular=(1.0, 1.0, 1.0),
          attenuation=(1.0, 0.05, 0.01)),
    Light("directional", direction=(-0.5, 0.3, 1.0), diffuse=(0.3, 0.3, 0.4), specular=(0.5, 0.5, 0.5)),
)
SHINY = Material(kd=(0.6, 0.4, 0.3), ks=(0.8, 0.8, 0.8), shininess=8.0)


def scene_with(camera: Camera, meshes, lights=LIGHTS, size=(W, H), background=(0.2, 0.3, 0.4), **shading) -> Scene:
    return Scene(Output(size[0], size[1], background), camera, tuple(meshes), tuple(lights), Shading(**shading))


def rotation(axis, degrees) -> np.ndarray:
    """Rodrigues: the rotation by `degrees` about `axis`."""
    k = np.asarray(axis, dtype=np.float64)
    k = k / np.linalg.norm(k)
    cross = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    a = np.radians(degrees)
    return np.eye(3) + np.sin(a) * cross + (1.0 - np.cos(a)) * cross @ cross


def opencv_look_at(eye, target, up) -> np.ndarray:
    """R of an OpenCV camera at `eye` looking at `target`: rows x right, y down, z forward."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (eye, target, up))
    f = (target - eye) / np.linalg.norm(target - eye)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    return np.array([s, -np.cross(s, f), f])


def two_mesh_scene(**shading) -> Scene:
    """A quad behind a tilted triangle (two meshes), seen obliquely by a fov camera; part of the image empty."""
    quad = make_mesh("quad", [[-1.0, -0.8, -0.5], [1.2, -0.8, -0.3], [1.0, 0.9, -0.6], [-0.9, 1.0, -0.4]],
                     [[0, 1, 2], [0, 2, 3]], material=SHINY)
    tilted = make_mesh("tri", [[-0.6, -0.5, 0.3], [0.7, -0.2, -0.1], [-0.1, 0.6, 0.5]], [[0, 1, 2]],
                       matrix=[[1.0, 0.0, 0.0, 0.1], [0.0, 0.9, 0.2, 0.0], [0.0, -0.2, 0.9, 0.05], [0, 0, 0, 1]],
                       material=Material(kd=(0.2, 0.7, 0.3)))
    camera = Camera(eye=(0.4, 0.5, 3.0), target=(0.0, 0.1, 0.0), up=(0.0, 1.0, 0.0), fov_y=50.0)
    return scene_with(camera, (quad, tilted), **shading)


def world_triangles(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3, 3) world vertex positions of every triangle in file order, and (T,) each one's mesh index."""
    corners, mesh_of = [], []
    for index, mesh in enumerate(scene.meshes):
        world = mesh.positions @ mesh.matrix[:3, :3].T + mesh.matrix[:3, 3]
        corners.append(world[mesh.faces])
        mesh_of.append(np.full(len(mesh.faces), index))
    return np.concatenate(corners), np.concatenate(mesh_of)


# --------------------------------------------------------------------------------------------------------
# OpenCV cameras


def test_opencv_pixel_centre_sees_the_ray_through_u_v():
    fx, fy, cx, cy = 52.0, 47.5, 30.3, 25.1
    R = rotation((0.3, -1.0, 0.4), 35.0)
    t = np.array([0.4, -0.7, 2.0])
    camera = Camera.from_opencv([fx, fy, cx, cy], np.hstack([R, t[:, None]]))

    def world_of(u, v, z):   # the world point that projects to (u, v) at camera depth z
        return R.T @ (np.array([(u - cx) * z / fx, (v - cy) * z / fy, z]) - t)

    # A tilted triangle around pixel (u, v) = (20, 10), its corners on the 1/256-pixel grid so that snapping
    # moves nothing: the position output is then exact to rounding.
    corners = np.array([world_of(18.0, 8.0, 2.5), world_of(23.0, 9.5, 3.0), world_of(19.5, 13.0, 3.5)])
    scene = scene_with(camera, [make_mesh("t", corners, [[0, 1, 2]])])
    out = render_reference_outputs(scene, ["triangle_id", "position", "depth", "mask"])
    assert out["triangle_id"][10, 20] == 0
    assert out["mask"].sum() > 4

    # X: where the ray of pixel (20, 10) meets the triangle's plane, and its projection is (20, 10)
    eye = -R.T @ t
    ray = R.T @ np.array([(20.0 - cx) / fx, (10.0 - cy) / fy, 1.0])
    normal = np.cross(corners[1] - corners[0], corners[2] - corners[0])
    X = eye + ray * (normal @ (corners[0] - eye)) / (normal @ ray)
    Xc = R @ X + t
    assert np.allclose([fx * Xc[0] / Xc[2] + cx, fy * Xc[1] / Xc[2] + cy], [20.0, 10.0], atol=1e-9, rtol=0)
    assert np.abs(out["position"][10, 20] - X).max() < 1e-9
    assert abs(out["depth"][10, 20] - Xc[2]) < 1e-9

    # Every covered pixel's position lies on its pixel's ray and its depth is its Xc.z.
    rows, cols = np.nonzero(out["mask"])
    p = out["position"][rows, cols]
    pc = p @ R.T + t
    assert np.abs(fx * pc[:, 0] / pc[:, 2] + cx - cols).max() < 1e-9
    assert np.abs(fy * pc[:, 1] / pc[:, 2] + cy - rows).max() < 1e-9
    assert np.abs(out["depth"][rows, cols] - pc[:, 2]).max() < 1e-9


@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
def test_opencv_camera_equivalent_to_fov_camera(method):
    fov_scene = two_mesh_scene(method=method)
    cam = fov_scene.camera
    f = (H / 2.0) / np.tan(np.radians(cam.fov_y) / 2.0)
    R = opencv_look_at(cam.eye, cam.target, cam.up)
    t = -R @ np.asarray(cam.eye)
    opencv = Camera.from_opencv([[f, 0.0, W / 2.0 - 0.5], [0.0, f, H / 2.0 - 0.5], [0.0, 0.0, 1.0]],
                                np.vstack([np.hstack([R, t[:, None]]), [0.0, 0.0, 0.0, 1.0]]),
                                near=cam.near, far=cam.far)
    opencv_scene = scene_with(opencv, fov_scene.meshes, method=method)
    names = ["color", "triangle_id", "depth", "position", "normal"]
    a = render_reference_outputs(fov_scene, names)
    b = render_reference_outputs(opencv_scene, names)
    assert np.array_equal(a["triangle_id"], b["triangle_id"])
    assert (a["triangle_id"] >= 0).any() and (a["triangle_id"] < 0).any()
    assert set(np.unique(a["triangle_id"])) == {-1, 0, 1, 2}
    for name in ("color", "position", "normal"):
        assert np.abs(a[name] - b[name]).max() < 1e-9, name
    covered = a["triangle_id"] >= 0
    assert np.abs(a["depth"][covered] - b["depth"][covered]).max() < 1e-9
    assert np.array_equal(render_reference(opencv_scene), b["color"])


# --------------------------------------------------------------------------------------------------------
# Orthographic cameras


def ortho_camera(eye=(1.0, 2.0, 5.0), target=(1.0, 2.0, 0.0), height=2.0) -> Camera:
    return Camera(eye=eye, target=target, up=(0.0, 1.0, 0.0), projection="orthographic", ortho_height=height,
                  near=0.1, far=20.0)


def square(x0, x1, y0, y1, z, material=Material()):
    return make_mesh("square", [[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], [[0, 1, 2], [0, 2, 3]],
                     material=material)


def test_orthographic_square_spans_expected_pixels_at_constant_depth():
    # ortho_height 2 over 48 rows: 24 px per world unit, both ways (the width follows the aspect). The eye at
    # (1, 2): world x = 1 + (i + 0.5 - 32) / 24 and y = 2 - (j + 0.5 - 24) / 24 at pixel (i, j)'s centre.
    scene = scene_with(ortho_camera(), [square(0.75, 1.75, 1.5, 2.25, -1.0)])
    out = render_reference_outputs(scene, ["mask", "depth", "position"])
    expected = np.zeros((H, W), dtype=bool)
    expected[18:36, 26:50] = True        # columns 32 + 24 (-0.25 .. 0.75), rows 24 - 24 (0.25 .. -0.5)
    assert np.array_equal(out["mask"], expected)
    assert np.abs(out["depth"][expected] - 6.0).max() < 1e-12
    assert np.all(np.isinf(out["depth"][~expected]))
    j, i = np.nonzero(expected)
    world = np.stack([1.0 + (i + 0.5 - 32) / 24, 2.0 - (j + 0.5 - 24) / 24, np.full(len(i), -1.0)], axis=-1)
    assert np.abs(out["position"][expected] - world).max() < 1e-12


@pytest.mark.parametrize("method", ["flat", "gouraud", "phong"])
def test_orthographic_view_vector_is_constant(method):
    ka, kd, ks, alpha = 0.05, 0.3, 0.5, 6.0
    material = Material(ka=(ka,) * 3, kd=(kd,) * 3, ks=(ks,) * 3, shininess=alpha)
    direction = np.array([0.4, 0.1, 1.0])
    lights = (Light("ambient", color=(1.0, 1.0, 1.0)), Light("directional", direction=tuple(direction)))
    plane = square(-3.0, 3.0, -3.0, 3.0, 0.0, material)
    ortho = render_reference_outputs(scene_with(ortho_camera((0.0, 0.0, 4.0), (0.0, 0.0, 0.0), 3.0), [plane],
                                                lights, method=method, model="phong"), ["color", "mask"])
    assert ortho["mask"].all()
    colours = ortho["color"].reshape(-1, 3)
    # The spec's equations with v = (0, 0, 1), the vector opposite the viewing direction, at every pixel.
    n, v = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 1.0])
    l = direction / np.linalg.norm(direction)
    r = 2.0 * (l @ n) * n - l
    expected = min(ka + kd * (l @ n) + ks * max(r @ v, 0.0) ** alpha, 1.0)
    assert expected < 1.0 and ks * max(r @ v, 0.0) ** alpha > 0.2
    assert np.abs(colours - expected).max() < 1e-12

    # Under a perspective camera at the same eye the view vector varies, and so does the highlight.
    persp = render_reference(scene_with(Camera(eye=(0.0, 0.0, 4.0), target=(0.0, 0.0, 0.0), fov_y=60.0),
                                        [plane], lights, method="phong", model="phong"))
    assert np.ptp(persp[..., 0]) > 1e-2


# --------------------------------------------------------------------------------------------------------
# Per-pixel outputs


@pytest.fixture(scope="module")
def outputs():
    scene = two_mesh_scene()
    return scene, render_reference_outputs(scene, list(OUTPUTS))


def test_outputs_dtypes_shapes_and_backgrounds(outputs):
    scene, out = outputs
    assert set(out) == set(OUTPUTS)
    shapes = {"color": (H, W, 3), "normal": (H, W, 3), "position": (H, W, 3), "barycentrics": (H, W, 3),
              "depth": (H, W), "triangle_id": (H, W), "mesh_id": (H, W), "mask": (H, W)}
    dtypes = {"triangle_id": np.int32, "mesh_id": np.int32, "mask": np.bool_}
    for name, array in out.items():
        assert array.shape == shapes[name], name
        assert array.dtype == dtypes.get(name, np.float64), name
    mask = out["mask"]
    assert mask.any() and (~mask).any()
    assert np.array_equal(mask, out["triangle_id"] >= 0)
    assert np.all(out["color"][~mask] == scene.output.background)
    assert np.all(np.isposinf(out["depth"][~mask])) and np.all(np.isfinite(out["depth"][mask]))
    for name in ("normal", "position", "barycentrics"):
        assert np.all(out[name][~mask] == 0.0), name
    assert np.all(out["triangle_id"][~mask] == -1) and np.all(out["mesh_id"][~mask] == -1)
    assert np.array_equal(out["color"], render_reference(scene))


def test_outputs_geometry_is_consistent(outputs):
    scene, out = outputs
    mask = out["mask"]
    corners, mesh_of = world_triangles(scene)
    tri = out["triangle_id"][mask]
    p = out["position"][mask]
    b = out["barycentrics"][mask]
    eye = np.asarray(scene.camera.eye)
    axis = np.asarray(scene.camera.target) - eye
    axis /= np.linalg.norm(axis)
    assert np.abs(out["depth"][mask] - (p - eye) @ axis).max() < 1e-9
    v = corners[tri]
    normal = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    assert np.abs(np.einsum("nc,nc->n", p - v[:, 0], normal)).max() < 1e-9          # on the triangle's plane
    assert np.abs(b.sum(axis=-1) - 1.0).max() < 1e-12
    assert b.min() >= -1e-12
    assert np.abs(np.einsum("nk,nkc->nc", b, v) - p).max() < 1e-9
    assert np.array_equal(out["mesh_id"][mask], mesh_of[tri])
    assert set(np.unique(out["mesh_id"])) == {-1, 0, 1}


def test_normal_output_per_method(outputs):
    scene, out = outputs
    mask = out["mask"]
    n = out["normal"][mask]
    assert np.abs(np.linalg.norm(n, axis=-1) - 1.0).max() < 1e-12
    corners, _ = world_triangles(scene)
    v = corners[out["triangle_id"][mask]]
    face = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    face /= np.linalg.norm(face, axis=-1, keepdims=True)
    flat = render_reference_outputs(scene, ["normal"], method="flat")["normal"]
    assert np.abs(flat[mask] - face).max() < 1e-12
    # Gouraud's normal is Phong's, and always renormalized, whatever `renormalize` says.
    for options in ({"method": "gouraud"}, {"renormalize": False}):
        assert np.array_equal(render_reference_outputs(scene, ["normal"], **options)["normal"], out["normal"])
    # The quad's vertex normals differ (it is not planar): its normals vary smoothly across it.
    quad = out["mesh_id"] == 0
    assert np.ptp(out["normal"][quad], axis=0).max() > 1e-3


def test_outputs_of_a_crop_are_the_full_frames(outputs):
    scene, out = outputs
    x0, y0, w, h = 10, 5, 30, 20
    crop = render_reference_outputs(scene, list(OUTPUTS), crop=(x0, y0, w, h))
    for name in OUTPUTS:
        assert np.array_equal(crop[name], out[name][y0:y0 + h, x0:x0 + w]), name


def test_only_the_outputs_asked_for():
    out = render_reference_outputs(two_mesh_scene(), ("depth", "mask"))
    assert set(out) == {"depth", "mask"}
    assert render_reference_outputs(two_mesh_scene(), []) == {}


def test_unknown_output_name():
    with pytest.raises(UsageError) as error:
        render_reference_outputs(two_mesh_scene(), ["color", "albedo"])
    message = str(error.value)
    assert "albedo" in message and all(name in message for name in OUTPUTS)
