"""Small scenes built in code for the tests (the tests never read ../shared)."""
from __future__ import annotations

import functools

import numpy as np

from clshade.meshes import make_mesh
from clshade.procedural import torus, uv_sphere
from clshade.scene import Camera, Light, Material, Output, Scene, Shading

QUAD = (np.array([[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [1.0, 1.0, 0.0], [-1.0, 1.0, 0.0]]),
        np.array([[0, 1, 2], [0, 2, 3]]))


def quad_mesh(z: float = 0.0, size: float = 1.0, material: Material = Material(), clockwise: bool = False,
              name: str = "quad"):
    positions, faces = QUAD
    positions = positions * [size, size, 1.0] + [0.0, 0.0, z]
    return make_mesh(name, positions, faces[:, ::-1] if clockwise else faces, material=material)


def scene_of(meshes, lights=(), *, width: int = 33, height: int = 33, eye=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0),
             fov_y: float = 60.0, near: float = 0.1, far: float = 100.0, background=(0.0, 0.0, 0.0),
             **shading) -> Scene:
    return Scene(Output(width, height, background), Camera(eye, target, (0.0, 1.0, 0.0), fov_y, near, far),
                 tuple(meshes), tuple(lights), Shading(**shading))


THREE_LIGHTS = (
    Light("ambient", color=(0.2, 0.15, 0.1)),
    Light("point", position=(1.5, 2.0, 2.5), diffuse=(0.9, 0.8, 0.7), specular=(1.0, 1.0, 1.0),
          attenuation=(1.0, 0.1, 0.02)),
    Light("directional", direction=(-1.0, 0.5, 0.8), diffuse=(0.3, 0.35, 0.5), specular=(0.4, 0.4, 0.6)),
)


@functools.lru_cache(maxsize=None)
def torus_meshes():
    """The torus scene's meshes, made once: every torus scene then shares their arrays, and so the reference's
    rasterization of them (tests/matching.py keys it on the arrays)."""
    ring = make_mesh("torus", *torus(64, 32),
                     material=Material(kd=(0.7, 0.3, 0.2), ks=(0.5, 0.5, 0.5), shininess=24.0,
                                       blinn_shininess=96.0))
    ball = make_mesh("sphere", *uv_sphere(24, 48, 0.45), material=Material(kd=(0.2, 0.5, 0.8)))
    for mesh in (ring, ball):   # shared by every test: none may change them in place
        for array in (mesh.positions, mesh.faces, mesh.vertex_normals, mesh.face_normals, mesh.matrix):
            array.flags.writeable = False
    return ring, ball


def torus_scene(size: int = 256, **shading) -> Scene:
    return scene_of(torus_meshes(), THREE_LIGHTS, width=size, height=size, eye=(0.3, 1.8, 2.6), fov_y=50.0,
                    background=(0.1, 0.1, 0.1), **shading)
