"""The reference renderer's cameras, written from the contract ("Cameras"): the GLU and glOrtho matrices, an
OpenCV pinhole's projection derived from u = fx x / z + cx, and the view of each camera form."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from clshade.scene import Camera


def look_at(eye, target, up) -> np.ndarray:
    """gluLookAt(eye, target, up) as a (4, 4) float64 matrix (column vectors: p_eye = V p_world)."""
    eye = np.asarray(eye, dtype=np.float64)
    rotation = look_at_rotation(eye, target, up)
    view = np.eye(4)
    view[:3, :3] = rotation
    view[:3, 3] = -rotation @ eye
    return view


def look_at_rotation(eye, target, up) -> np.ndarray:
    """The (3, 3) rotation of gluLookAt: rows s, u, -f. Applied to eye-relative points (p - eye)."""
    eye, target, up = (np.asarray(a, dtype=np.float64) for a in (eye, target, up))
    f = target - eye
    f = f / np.linalg.norm(f)
    s = np.cross(f, up)
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    return np.array([s, u, -f])


def perspective(fov_y: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective(fov_y degrees, aspect, near, far) as a (4, 4) float64 matrix (eye -> clip space)."""
    f = 1.0 / np.tan(np.radians(fov_y) / 2.0)
    return np.array([
        [f / aspect, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
        [0.0, 0.0, (far + near) / (near - far), 2.0 * far * near / (near - far)],
        [0.0, 0.0, -1.0, 0.0],
    ])


def orthographic(left: float, right: float, bottom: float, top: float, near: float, far: float) -> np.ndarray:
    """glOrtho(left, right, bottom, top, near, far) as a (4, 4) float64 matrix (eye -> clip space, w = 1)."""
    return np.array([
        [2.0 / (right - left), 0.0, 0.0, -(right + left) / (right - left)],
        [0.0, 2.0 / (top - bottom), 0.0, -(top + bottom) / (top - bottom)],
        [0.0, 0.0, -2.0 / (far - near), -(far + near) / (far - near)],
        [0.0, 0.0, 0.0, 1.0],
    ])


def opencv_projection(fx: float, fy: float, cx: float, cy: float, width: int, height: int, near: float,
                      far: float) -> np.ndarray:
    """OpenCV camera coordinates (x right, y down, z forward) -> clip space, as a (4, 4) float64 matrix.

    Derived from the contract: pixel column u = fx x / z + cx is the point u + 0.5 in pixel units (pixel i's
    centre at i + 0.5), and pixel units are (x_ndc + 1) W / 2 across and (1 - y_ndc) H / 2 down. With w = z:
    x_ndc = 2 (fx x / z + cx + 0.5) / W - 1, so x_clip = (2 fx / W) x + ((2 cx + 1) / W - 1) z;
    y_ndc = 1 - 2 (fy y / z + cy + 0.5) / H, so y_clip = -(2 fy / H) y + (1 - (2 cy + 1) / H) z;
    z_ndc = A + B / z with -1 at z = near and +1 at z = far: A = (far + near) / (far - near),
    B = 2 far near / (near - far) (the same window z as gluPerspective at the same distance).
    """
    return np.array([
        [2.0 * fx / width, 0.0, (2.0 * cx + 1.0) / width - 1.0, 0.0],
        [0.0, -2.0 * fy / height, 1.0 - (2.0 * cy + 1.0) / height, 0.0],
        [0.0, 0.0, (far + near) / (far - near), 2.0 * far * near / (near - far)],
        [0.0, 0.0, 1.0, 0.0],
    ])


@dataclass(frozen=True)
class _View:
    """What the reference needs of a camera, for eye-relative world points p = X - eye.

    rotation: (3, 3), p -> view coordinates (OpenGL eye space, or OpenCV camera space); projection: (4, 4),
    view coordinates -> clip; depth_sign: distance along the viewing axis = depth_sign * view z (-1 for
    OpenGL's eye space, which looks down -z; +1 for OpenCV's); to_viewer: for an orthographic camera the
    constant unit vector toward the viewer (opposite the viewing direction), else None (v is toward the eye).
    """

    rotation: np.ndarray
    projection: np.ndarray
    depth_sign: float
    to_viewer: Optional[np.ndarray]

    @property
    def axis(self) -> np.ndarray:
        """(3,) the unit viewing direction in world space: depth = dot(X - eye, axis)."""
        return self.depth_sign * self.rotation[2]


def camera_view(camera: Camera, width: int, height: int) -> _View:
    """The `_View` of each of the contract's camera forms on a width x height image."""
    if camera.intrinsics is not None:
        rt = np.asarray(camera.world_to_camera, dtype=np.float64)
        # Xc = R X + t = R (X - eye) + (R eye + t), and R eye + t = 0 for eye = -R^T t: eye-relative, Xc = R p.
        fx, fy, cx, cy = (float(k) for k in camera.intrinsics)
        return _View(rotation=rt[:3, :3].copy(),
                     projection=opencv_projection(fx, fy, cx, cy, width, height, camera.near, camera.far),
                     depth_sign=1.0, to_viewer=None)
    rotation = look_at_rotation(camera.eye, camera.target, camera.up)
    if camera.projection == "orthographic":
        h = float(camera.ortho_height)
        w = h * width / height
        return _View(rotation=rotation,
                     projection=orthographic(-w / 2.0, w / 2.0, -h / 2.0, h / 2.0, camera.near, camera.far),
                     depth_sign=-1.0, to_viewer=rotation[2].copy())   # row -f: opposite the viewing direction
    return _View(rotation=rotation, projection=perspective(camera.fov_y, width / height, camera.near, camera.far),
                 depth_sign=-1.0, to_viewer=None)
