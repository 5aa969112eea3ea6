"""Scenes for the tests of the float64 reference renderer (test_reference_*.py), built from plain `Mesh`es without
clshade's loader, so that the reference is checked on its own.

Most scenes use the "unit camera": eye (0, 0, 1) looking at the origin, fov_y 90, a square image, so a
world point (x, y, 0) lands exactly at NDC (x, y) and pixel (i, j) samples the world point
(2 (i + 0.5) / W - 1, 1 - 2 (j + 0.5) / H, 0). Expected colours are computed in the tests from the spec's
equations.
"""
from __future__ import annotations

import numpy as np

from clshade.scene import Camera, Material, Mesh, Output, Scene, Shading


def make_mesh(positions, faces, vertex_normals=None, material=Material(), matrix=None, name="m") -> Mesh:
    """A Mesh with face normals normalize((p1 - p0) x (p2 - p0)) and, unless given, area-weighted vertex
    normals (the spec's "vertex" normals, without welding)."""
    positions = np.asarray(positions, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    p0, p1, p2 = (positions[faces[:, k]] for k in range(3))
    cross = np.cross(p1 - p0, p2 - p0)
    length = np.linalg.norm(cross, axis=1, keepdims=True)
    face_normals = np.divide(cross, length, out=np.zeros_like(cross), where=length > 0)
    if vertex_normals is None:
        summed = np.zeros_like(positions)
        for k in range(3):
            np.add.at(summed, faces[:, k], cross)
        length = np.linalg.norm(summed, axis=1, keepdims=True)
        vertex_normals = np.divide(summed, length, out=np.zeros_like(summed), where=length > 0)
    return Mesh(name=name, positions=positions, faces=faces,
                vertex_normals=np.asarray(vertex_normals, dtype=np.float64), face_normals=face_normals,
                matrix=np.eye(4) if matrix is None else np.asarray(matrix, dtype=np.float64), material=material)


UNIT_CAMERA = Camera(eye=(0.0, 0.0, 1.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), fov_y=90.0,
                     near=0.1, far=100.0)


def make_scene(meshes, lights=(), size=16, camera=UNIT_CAMERA, background=(0.0, 0.0, 0.0), **shading):
    width, height = (size, size) if isinstance(size, int) else size
    return Scene(output=Output(width, height, background), camera=camera, meshes=tuple(meshes),
                 lights=tuple(lights), shading=Shading(**shading))


def pixel_world_points(size: int) -> tuple[np.ndarray, np.ndarray]:
    """World points (x, y) on the plane z = 0 that the unit camera's pixel centres see, each (H, W)."""
    centres = (np.arange(size) + 0.5) / size * 2.0
    x = centres[None, :] - 1.0
    y = 1.0 - centres[:, None]
    return np.broadcast_to(x, (size, size)), np.broadcast_to(y, (size, size))


def pixel_to_world(px: float, py: float, size: int) -> tuple[float, float, float]:
    """A point given in pixel units (y down) as the world point on z = 0 the unit camera maps there."""
    return (2.0 * px / size - 1.0, 1.0 - 2.0 * py / size, 0.0)


# Big triangle in z = 0, counter-clockwise seen from +z (front-facing), covering all of NDC [-1, 1]^2.
BIG = [(-4.0, -4.0, 0.0), (4.0, -4.0, 0.0), (0.0, 4.0, 0.0)]
MATERIAL = Material(ka=(0.1, 0.2, 0.3), kd=(0.5, 0.4, 0.3), ks=(0.3, 0.25, 0.2), shininess=8.0,
                    blinn_shininess=20.0)
