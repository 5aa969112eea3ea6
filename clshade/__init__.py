"""clshade: shaded triangle meshes rendered by OpenCL kernels.

    scene = clshade.load_scene("scene.toml")
    image = clshade.render(scene)                    # (height, width, 3) float32, linear RGB in [0, 1]
    frame = clshade.render(scene, outputs=("depth", "triangle_id"))   # a Frame: frame.depth, frame["triangle_id"]
    renderer = clshade.Renderer(scene)               # keeps context, programs and buffers for many frames
    images = renderer.render_many(clshade.orbit(scene.camera, 100))    # (100, height, width, 3)
    print(clshade.compare(image, clshade.reference.render_reference(scene)))
"""
from clshade import reference
from clshade.api import render
from clshade.compare import Comparison, compare
from clshade.default_scene import default_scene
from clshade.errors import ClshadeError, DeviceError, SceneError, UsageError
from clshade.outputs import OUTPUTS, Frame
from clshade.renderer import Renderer
from clshade.scene import Camera, Light, Material, Mesh, Output, Scene, Shading
from clshade.scenefile import load_scene
from clshade.views import orbit

__all__ = [
    "OUTPUTS", "Camera", "ClshadeError", "Comparison", "DeviceError", "Frame", "Light", "Material", "Mesh",
    "Output", "Renderer", "Scene", "SceneError", "Shading", "UsageError", "compare", "default_scene", "load_scene",
    "orbit", "reference", "render",
]
