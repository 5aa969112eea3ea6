"""The exact image of a sphere: each pixel's ray cast analytically, the true normal, the scene's own equations.

The accuracy ceiling for a tessellated sphere: a uv_sphere mesh of any tessellation converges to this image,
so the SSIM against it shows what the triangles themselves (and Gouraud's per-vertex lighting) lose, which
the reference renderer, drawing the same triangles, cannot.

    from exact_sphere import exact_sphere
    image = exact_sphere(scene, centre=(0, 0, 0), radius=1.0)     # (H, W, 3) float64 in [0, 1]
"""
from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from clshade.reference import _eye_relative_lights, grid_positions, lighting, look_at_rotation
from clshade.scene import Material, Scene


def pixel_rays(scene: Scene, position: tuple[float, float] = (0.5, 0.5)) -> np.ndarray:
    """(H, W, 3) float64 world-space directions from the eye through each pixel's point at `position` (in pixel
    units from its top-left corner; the centre by default), scaled so that the eye-space z of each direction is
    -1 (a ray parameter t is then the eye-space depth, -z_eye).

    gluLookAt / gluPerspective as the scene format says: pixel (i, j)'s centre is (i + 0.5, j + 0.5), NDC x = -1
    at the left edge and y = +1 at the top edge.
    """
    cam, width, height = scene.camera, scene.output.width, scene.output.height
    tan_half = np.tan(np.radians(cam.fov_y) / 2.0)
    x_ndc = 2.0 * (np.arange(width) + position[0]) / width - 1.0
    y_ndc = 1.0 - 2.0 * (np.arange(height) + position[1]) / height
    eye_dirs = np.empty((height, width, 3))
    eye_dirs[..., 0] = x_ndc[None, :] * tan_half * width / height
    eye_dirs[..., 1] = y_ndc[:, None] * tan_half
    eye_dirs[..., 2] = -1.0
    rotation = look_at_rotation(cam.eye, cam.target, cam.up)     # world -> eye; its transpose is the inverse
    return eye_dirs @ rotation


def exact_sphere(scene: Scene, centre: Sequence[float], radius: float, *, material: Optional[Material] = None,
                 model: Optional[str] = None, grid: int = 1) -> np.ndarray:
    """(H, W, 3) float64 in [0, 1]: the sphere (world `centre`, `radius`) ray cast at every pixel centre (grid 1:
    grid_positions(1) is the centre), or with grid > 1 the mean over a grid x grid regular grid of points of each
    pixel (clshade.reference.grid_positions): the exact image integrated over the pixels' area, as the ideal image
    is.

    The nearest hit between the near and far planes is lit with `clshade.reference.lighting` (eye-relative
    positions and lights, the exact normal (p - c) / r, v toward the eye), clamped to [0, 1]; other pixels
    are the background. material: default the scene's first mesh's (the sphere's); model: default the
    scene's `[shading]` model.
    """
    material = scene.meshes[0].material if material is None else material
    model = scene.shading.model if model is None else model
    return np.mean([_cast(scene, centre, radius, material, model, position) for position in grid_positions(grid)],
                   axis=0)


def _cast(scene: Scene, centre: Sequence[float], radius: float, material: Material, model: str,
          position: tuple[float, float]) -> np.ndarray:
    """exact_sphere's image at each pixel's point at `position`."""
    eye = np.asarray(scene.camera.eye, dtype=np.float64)
    c = np.asarray(centre, dtype=np.float64) - eye               # eye-relative, as the reference works
    d = pixel_rays(scene, position).reshape(-1, 3)
    # |t d - c|^2 = r^2  <=>  (d.d) t^2 - 2 (d.c) t + (c.c - r^2) = 0
    a = np.einsum("ij,ij->i", d, d)
    b = d @ c
    discriminant = b * b - a * (c @ c - radius * radius)
    root = np.sqrt(np.maximum(discriminant, 0.0))
    near, far = scene.camera.near, scene.camera.far
    t = np.full(len(d), np.inf)
    for candidate in ((b + root) / a, (b - root) / a):          # far root first, so the near one wins
        ok = (discriminant >= 0.0) & (candidate >= near) & (candidate <= far)
        t = np.where(ok, candidate, t)
    hit = np.isfinite(t)
    p = t[hit, None] * d[hit]
    n = (p - c) / radius
    v = -p / np.linalg.norm(p, axis=-1, keepdims=True)
    lights = _eye_relative_lights(scene)
    image = np.empty((len(d), 3))
    image[:] = np.asarray(scene.output.background, dtype=np.float64)
    image[hit] = np.clip(lighting(p, n, v, material, lights, model), 0.0, 1.0)
    return image.reshape(scene.output.height, scene.output.width, 3)
