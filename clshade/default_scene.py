"""The built-in scene `clshade render` draws when given no scene file: a torus over a floor, lit by an
ambient, a point and a directional light."""
from __future__ import annotations

from clshade.meshes import make_mesh
from clshade.procedural import plane, torus
from clshade.scene import Camera, Light, Material, Output, Scene, Shading


def default_scene(width: int = 640, height: int = 480) -> Scene:
    ring = make_mesh("torus", *torus(96, 48), material=Material(kd=(0.8, 0.25, 0.2), ks=(0.6, 0.6, 0.6),
                                                                  shininess=48.0, blinn_shininess=192.0))
    floor = make_mesh("floor", *plane(6.0, 8, y=-0.45), material=Material(kd=(0.5, 0.55, 0.6), ks=(0.1, 0.1, 0.1),
                                                                          shininess=8.0, blinn_shininess=32.0))
    return Scene(
        output=Output(width, height, (0.05, 0.05, 0.08)),
        camera=Camera(eye=(0.0, 1.6, 3.2), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), fov_y=45.0,
                      near=0.1, far=100.0),
        meshes=(ring, floor),
        lights=(
            Light("ambient", color=(0.15, 0.15, 0.15)),
            Light("point", position=(2.0, 3.0, 2.5), diffuse=(1.0, 0.95, 0.9), specular=(1.0, 0.95, 0.9),
                  attenuation=(1.0, 0.05, 0.01)),
            Light("directional", direction=(-1.0, 0.8, 0.3), diffuse=(0.25, 0.3, 0.5), specular=(0.25, 0.3, 0.5)),
        ),
        shading=Shading(),
    )
