"""The host's float64 camera and model matrices (OpenGL conventions: column vectors, p' = M p)."""
from __future__ import annotations

import math

import numpy as np

from clshade.scene import Camera


def view_rotation(camera: Camera) -> np.ndarray:
    """World directions to eye space (4x4), the camera looking down -z: gluLookAt's, or OpenCV's R with its y and
    z axes turned to OpenGL's (y up, z toward the viewer)."""
    if camera.world_to_camera is None:
        return look_at_rotation(camera)
    rotation = np.eye(4)
    rotation[:3, :3] = np.asarray(camera.world_to_camera, dtype=np.float64)[:3, :3] * [[1.0], [-1.0], [-1.0]]
    return rotation


def projection(camera: Camera, width: int, height: int) -> np.ndarray:
    """Eye space to clip space for a width x height image, by the camera's form."""
    if camera.intrinsics is not None:
        return opencv_projection(camera.intrinsics, width, height, camera.near, camera.far)
    if camera.projection == "orthographic":
        half_height = camera.ortho_height / 2.0
        return orthographic(half_height * width / height, half_height, camera.near, camera.far)
    return perspective(camera.fov_y, width / height, camera.near, camera.far)


def view_axis(camera: Camera) -> np.ndarray:
    """The unit world direction the camera looks along (eye space -z)."""
    return -view_rotation(camera)[2, :3]


def look_at_rotation(camera: Camera) -> np.ndarray:
    """gluLookAt's rotation (4x4): world directions to eye space, the camera looking down -z."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (camera.eye, camera.target, camera.up))
    forward = target - eye
    forward /= np.linalg.norm(forward)
    side = _cross(forward, up)
    side /= np.linalg.norm(side)
    true_up = _cross(side, forward)
    rotation = np.eye(4)
    rotation[0, :3], rotation[1, :3], rotation[2, :3] = side, true_up, -forward
    return rotation


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """numpy.cross's products and differences for two 3-vectors, without its general machinery's cost (a tenth of
    a millisecond twice a view, in render_many's loop)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def perspective(fov_y: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective: eye space to clip space."""
    f = 1.0 / math.tan(math.radians(fov_y) / 2.0)
    return np.array([
        [f / aspect, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
        [0.0, 0.0, (far + near) / (near - far), 2.0 * far * near / (near - far)],
        [0.0, 0.0, -1.0, 0.0],
    ])


def orthographic(half_width: float, half_height: float, near: float, far: float) -> np.ndarray:
    """glOrtho(-half_width, half_width, -half_height, half_height, near, far): eye space to clip space (w = 1)."""
    return np.array([
        [1.0 / half_width, 0.0, 0.0, 0.0],
        [0.0, 1.0 / half_height, 0.0, 0.0],
        [0.0, 0.0, -2.0 / (far - near), -(far + near) / (far - near)],
        [0.0, 0.0, 0.0, 1.0],
    ])


def opencv_projection(intrinsics: tuple[float, float, float, float], width: int, height: int, near: float,
                      far: float) -> np.ndarray:
    """OpenCV's pinhole as an OpenGL projection: u = fx x / z + cx lands at NDC x = 2 (u + 0.5) / W - 1 (OpenCV
    puts pixel u's centre at integer u), v likewise with NDC y growing up; depth as gluPerspective's."""
    fx, fy, cx, cy = intrinsics
    return np.array([
        [2.0 * fx / width, 0.0, 1.0 - 2.0 * (cx + 0.5) / width, 0.0],
        [0.0, 2.0 * fy / height, 2.0 * (cy + 0.5) / height - 1.0, 0.0],
        [0.0, 0.0, (far + near) / (near - far), 2.0 * far * near / (near - far)],
        [0.0, 0.0, -1.0, 0.0],
    ])


def translation(offset: np.ndarray) -> np.ndarray:
    matrix = np.eye(4)
    matrix[:3, 3] = offset
    return matrix


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """The inverse transpose of the model matrix's upper 3x3: it keeps normals perpendicular to surfaces."""
    return np.linalg.inv(model[:3, :3]).T
