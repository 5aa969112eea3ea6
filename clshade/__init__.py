"""clshade: shaded triangle meshes rendered by OpenCL kernels.

    scene = clshade.load_scene("scene.toml")
    image = clshade.render(scene)                    # (height, width, 3) float32, linear RGB in [0, 1]
    renderer = clshade.Renderer(scene)               # keeps context, programs and buffers for many frames
    print(clshade.compare(image, clshade.reference.render_reference(scene)))
"""
from clshade import reference
from clshade.api import render
from clshade.compare import Comparison, compare
from clshade.default_scene import default_scene
from clshade.errors import ClshadeError, DeviceError, SceneError
from clshade.renderer import Renderer
from clshade.scene import Camera, Light, Material, Mesh, Output, Scene, Shading
from clshade.scenefile import load_scene

__all__ = [
    "Camera", "ClshadeError", "Comparison", "DeviceError", "Light", "Material", "Mesh", "Output", "Renderer",
    "Scene", "SceneError", "Shading", "compare", "default_scene", "load_scene", "reference", "render",
]
