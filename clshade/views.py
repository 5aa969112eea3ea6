"""Cameras for many views of one scene (Renderer.render_many and iter_views draw them)."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from clshade.errors import UsageError
from clshade.scene import Camera, opencv_camera


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """The rotation by `angle` radians about the unit vector `axis` (Rodrigues' formula)."""
    x, y, z = axis
    cross = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * cross + (1.0 - math.cos(angle)) * cross @ cross


def orbit(camera: Camera, n: int) -> list[Camera]:
    """n cameras evenly spaced in azimuth about the camera's target, at its distance and elevation: the camera
    turned by 360 k / n degrees about the axis through its target along its up, the first the camera itself. An
    OpenCV camera turns as a rigid body, its intrinsics kept (its target is the point Camera describes)."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise UsageError(f"orbit: n: expected a whole number of views >= 1, got {n!r}")
    eye, target, up = (np.asarray(v, dtype=np.float64) for v in (camera.eye, camera.target, camera.up))
    axis = up / np.linalg.norm(up)
    views = [camera]
    for k in range(1, n):
        turn = _rotation(axis, 2.0 * math.pi * k / n)
        turned_eye = target + turn @ (eye - target)
        if camera.world_to_camera is None:
            views.append(replace(camera, eye=tuple(turned_eye.tolist())))
            continue
        rotation = np.asarray(camera.world_to_camera, dtype=np.float64)[:3, :3] @ turn.T
        world_to_camera = np.eye(4)
        world_to_camera[:3, :3], world_to_camera[:3, 3] = rotation, -rotation @ turned_eye
        views.append(opencv_camera(camera.intrinsics, tuple(tuple(row) for row in world_to_camera.tolist()),
                                   camera.near, camera.far))
    return views
