"""The host's float64 camera and model matrices (OpenGL conventions: column vectors, p' = M p)."""
from __future__ import annotations

import math

import numpy as np

from clshade.scene import Camera


def look_at_rotation(camera: Camera) -> np.ndarray:
    """gluLookAt's rotation (4x4): world directions to eye space, the camera looking down -z."""
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (camera.eye, camera.target, camera.up))
    forward = target - eye
    forward /= np.linalg.norm(forward)
    side = np.cross(forward, up)
    side /= np.linalg.norm(side)
    true_up = np.cross(side, forward)
    rotation = np.eye(4)
    rotation[0, :3], rotation[1, :3], rotation[2, :3] = side, true_up, -forward
    return rotation


def perspective(fov_y: float, aspect: float, near: float, far: float) -> np.ndarray:
    """gluPerspective: eye space to clip space."""
    f = 1.0 / math.tan(math.radians(fov_y) / 2.0)
    return np.array([
        [f / aspect, 0.0, 0.0, 0.0],
        [0.0, f, 0.0, 0.0],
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
