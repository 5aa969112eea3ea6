"""The validated scene: what every later stage trusts.

A `Scene` is built by `clshade.scenefile.load_scene` (from TOML) or directly by code (the built-in default
scene). All geometry is float64 on the host; the pipeline converts to float32 relative to the eye.

Plain data that every layer imports, so it imports none of them: the checks of what a caller may change
(`Scene.with_options`: the size and the `[shading]` options) are here, with their limits, over `checks.py`;
everything else a scene file or a code-built scene is held to is checked by `scenefile.py`.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal, Optional

import numpy as np

from clshade import checks

Vec3 = tuple[float, float, float]

METHODS = ("flat", "gouraud", "phong")
MODELS = ("phong", "blinn-phong")
CULLS = ("none", "back")
PRECISIONS = ("float32", "float64")
MATHS = ("precise", "fast")
KERNELS = ("specialized", "generic")
SAMPLE_SHADINGS = ("sample", "pixel")
SHADING_CHOICES = {"method": METHODS, "model": MODELS, "cull": CULLS, "precision": PRECISIONS, "math": MATHS,
                   "kernels": KERNELS, "sample_shading": SAMPLE_SHADINGS}
SAMPLE_COUNTS = (1, 4, 16)

MAX_SIDE = 16384          # px: output width and height, each 1 ..= MAX_SIDE
MAX_PIXELS = 2 ** 26      # px: width * height


@dataclass(frozen=True)
class Output:
    width: int
    height: int
    background: Vec3 = (0.0, 0.0, 0.0)
    samples: int = 1       # per pixel (SAMPLE_COUNTS): above 1 the colour is their mean, anti-aliased


PROJECTIONS = ("perspective", "orthographic")


@dataclass(frozen=True)
class Camera:
    """One of the contract's three camera forms (docs/scene-format.md, "Cameras").

    - perspective (the default): gluLookAt(eye, target, up) then gluPerspective(fov_y degrees, width / height,
      near, far);
    - orthographic: gluLookAt(eye, target, up) then glOrtho over `ortho_height` world units of the image's
      height (the width follows the aspect);
    - OpenCV's calibrated pinhole (`Camera.from_opencv`): `intrinsics` (fx, fy, cx, cy) in pixels and
      `world_to_camera`, the 4x4 [R | t] rows (x right, y down, z forward). Its eye, target and up are then
      derived from it: the camera centre -R^T t, the point of the optical axis nearest the world origin (a
      point ahead of the camera where that is behind it), and -R^T y; the view is R itself.
    """

    eye: Vec3
    target: Vec3
    up: Vec3 = (0.0, 1.0, 0.0)
    fov_y: float = 45.0
    near: float = 0.1
    far: float = 100.0
    projection: Literal["perspective", "orthographic"] = "perspective"
    ortho_height: Optional[float] = None
    intrinsics: Optional[tuple[float, float, float, float]] = None
    world_to_camera: Optional[tuple[tuple[float, float, float, float], ...]] = None

    @classmethod
    def from_opencv(cls, K: Any, world_to_camera: Any, *, near: float = 0.1, far: float = 100.0) -> "Camera":
        """OpenCV's camera: K, the 3x3 camera matrix (or [fx, fy, cx, cy]), and world_to_camera, the 4x4 (or
        3x4) [R | t] that takes a world point X to R X + t. Skew is refused; the rest is checked by the scene
        file's rules when the camera is used (a Renderer, update(), render())."""
        k = np.asarray(K, dtype=np.float64)
        if k.shape == (3, 3):
            if k[0, 1] != 0.0:
                raise checks.error("<camera>", "K[0][1]", f"skew is not supported, got {float(k[0, 1])!r}")
            if k[1, 0] != 0.0 or tuple(k[2]) != (0.0, 0.0, 1.0):
                raise checks.error("<camera>", "K", "expected [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]")
            intrinsics = (k[0, 0], k[1, 1], k[0, 2], k[1, 2])
        elif k.shape == (4,):
            intrinsics = tuple(k)
        else:
            raise checks.error("<camera>", "K", f"expected a 3x3 matrix or [fx, fy, cx, cy], got shape {k.shape}")
        rt = np.asarray(world_to_camera, dtype=np.float64)
        if rt.shape == (3, 4):
            rt = np.vstack([rt, [0.0, 0.0, 0.0, 1.0]])
        if rt.shape != (4, 4):
            raise checks.error("<camera>", "world_to_camera", f"expected a 4x4 or 3x4 [R | t], got shape {rt.shape}")
        return opencv_camera(tuple(float(v) for v in intrinsics),
                             tuple(tuple(float(v) for v in row) for row in rt), near, far)


def opencv_camera(intrinsics: tuple[float, float, float, float], world_to_camera: tuple, near: float,
                  far: float) -> Camera:
    """The Camera of OpenCV's intrinsics and [R | t] rows, its eye, target and up derived (see Camera)."""
    rt = np.asarray(world_to_camera, dtype=np.float64)
    rotation, t = rt[:3, :3], rt[:3, 3]
    with np.errstate(all="ignore"):   # the checks of R and t come when the camera is validated
        eye = -rotation.T @ t
        forward, up = rotation[2], -rotation[1]
        ahead = max(float(-eye @ forward), 1.0)   # along the axis to the point nearest the origin, if ahead
        target = eye + ahead * forward
    return Camera(eye=tuple(float(v) for v in eye), target=tuple(float(v) for v in target),
                  up=tuple(float(v) for v in up), near=near, far=far, intrinsics=intrinsics,
                  world_to_camera=world_to_camera)


def resized_camera(camera: Camera, old_size: tuple[int, int], new_size: tuple[int, int]) -> Camera:
    """The camera of a resized image: a fov or orthographic camera is the same (its aspect follows the size);
    OpenCV intrinsics scale as a resize does, fx' = fx W' / W and cx' = (cx + 0.5) W' / W - 0.5."""
    if camera.intrinsics is None or old_size == new_size:
        return camera
    fx, fy, cx, cy = camera.intrinsics
    sx, sy = new_size[0] / old_size[0], new_size[1] / old_size[1]
    return replace(camera, intrinsics=(fx * sx, fy * sy, (cx + 0.5) * sx - 0.5, (cy + 0.5) * sy - 0.5))


@dataclass(frozen=True)
class Shading:
    method: Literal["flat", "gouraud", "phong"] = "phong"
    model: Literal["phong", "blinn-phong"] = "phong"
    cull: Literal["none", "back"] = "none"
    precision: Literal["float32", "float64"] = "float32"
    math: Literal["precise", "fast"] = "precise"
    renormalize: bool = True
    kernels: Literal["specialized", "generic"] = "specialized"
    # with output.samples above 1: "sample" lights every sample (supersampling, the definition), "pixel" each
    # triangle once per pixel at the mean of the samples it covers (multisampling)
    sample_shading: Literal["sample", "pixel"] = "sample"


@dataclass(frozen=True)
class Material:
    ka: Vec3 = (0.1, 0.1, 0.1)
    kd: Vec3 = (0.8, 0.8, 0.8)
    ks: Vec3 = (0.5, 0.5, 0.5)
    shininess: float = 32.0                   # alpha, Phong model
    blinn_shininess: Optional[float] = None   # beta, Blinn-Phong model; None: 4 * shininess, as in a scene file

    def __post_init__(self) -> None:
        if self.blinn_shininess is None:
            object.__setattr__(self, "blinn_shininess", 4.0 * self.shininess)


@dataclass(frozen=True)
class Light:
    """One light. `diffuse` and `specular` are I_d and I_s (both `color` unless given); ambient uses `color`.

    position: world-space point (type "point"); direction: world-space vector toward the light, not
    normalized (type "directional"); attenuation (a, b, c) of 1 / (a + b d + c d^2) (type "point").
    """

    type: Literal["ambient", "point", "directional"]
    color: Vec3 = (1.0, 1.0, 1.0)
    diffuse: Optional[Vec3] = None    # None: color
    specular: Optional[Vec3] = None   # None: color
    position: Optional[Vec3] = None
    direction: Optional[Vec3] = None
    attenuation: Vec3 = (1.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for field_name in ("diffuse", "specular"):
            if getattr(self, field_name) is None:
                object.__setattr__(self, field_name, self.color)


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh ready to draw, in object space (after `fit`, before `matrix`).

    positions: (V, 3) float64; faces: (F, 3) int64, each index < V;
    vertex_normals: (V, 3) float64, unit length or exactly zero ("no direction": the face normal is used);
    face_normals: (F, 3) float64, normalize((p1 - p0) x (p2 - p0)), exactly zero for degenerate faces;
    matrix: (4, 4) float64 model matrix (affine, invertible), column vectors.
    `normals="face"` meshes are unwelded by the loader (three vertices per face carrying its normal).
    """

    name: str
    positions: np.ndarray
    faces: np.ndarray
    vertex_normals: np.ndarray
    face_normals: np.ndarray
    matrix: np.ndarray = field(default_factory=lambda: np.eye(4))
    material: Material = field(default_factory=Material)


@dataclass(frozen=True, eq=False)
class Scene:
    output: Output
    camera: Camera
    meshes: tuple[Mesh, ...]
    lights: tuple[Light, ...] = ()
    shading: Shading = field(default_factory=Shading)
    path: Optional[Path] = None   # the scene file, for messages; None for scenes built in code

    @property
    def name(self) -> str:
        return self.path.name if self.path is not None else "<scene>"

    def with_options(self, *, size: Optional[tuple[int, int]] = None, samples: Optional[int] = None,
                     **shading: object) -> "Scene":
        """A copy with the output size, samples and/or `[shading]` options replaced (None values are ignored)."""
        scene = self
        if size is not None:
            width, height = validate_size(self.name, size)
            camera = resized_camera(scene.camera, (scene.output.width, scene.output.height), (width, height))
            scene = replace(scene, output=replace(scene.output, width=width, height=height), camera=camera)
        if samples is not None:
            scene = replace(scene, output=replace(scene.output, samples=validate_samples(self.name, samples)))
        chosen = {k: v for k, v in shading.items() if v is not None}
        if chosen:
            scene = replace(scene, shading=validate_shading(self.name, {**self.shading.__dict__, **chosen},
                                                             key_prefix="option "))
        return scene


# ---------------------------------------------------------------------------------------------------------------
# What a caller may change: checked here, for Scene.with_options, and by the scene file reader with the same rules


def validate_size(scene_name: str, size: Any, key_prefix: str = "option size.") -> tuple[int, int]:
    """(width, height) in pixels: integers, each 1 ..= 16384, and width * height <= 2^26.

    key_prefix names the keys in messages: "option size." for the library/CLI size option (`option size.width`),
    "output." for the scene file (`output.width`).
    """
    if not isinstance(size, (list, tuple)) or len(size) != 2:
        raise checks.error(scene_name, key_prefix.rstrip("."), f"expected (width, height), got {checks.show(size)}")
    width_key, height_key = f"{key_prefix}width", f"{key_prefix}height"
    width, height = checks.integer(scene_name, width_key, size[0]), checks.integer(scene_name, height_key, size[1])
    for key, side in ((width_key, width), (height_key, height)):
        if not 1 <= side <= MAX_SIDE:
            raise checks.error(scene_name, key, f"must be in 1..{MAX_SIDE}, got {side}")
    if width * height > MAX_PIXELS:
        raise checks.error(scene_name, f"{width_key} * {height_key}",
                           f"must be <= 2^26 = {MAX_PIXELS} pixels, got {width} * {height} = {width * height}")
    return width, height


def validate_samples(scene_name: str, value: Any, key: str = "option samples") -> int:
    """Samples per pixel: 1, 4 or 16. key names it in messages: "output.samples" in a scene file."""
    samples = checks.integer(scene_name, key, value)
    if samples not in SAMPLE_COUNTS:
        raise checks.error(scene_name, key, f"must be 1, 4 or 16, got {samples}")
    return samples


def validate_shading(scene_name: str, table: dict, key_prefix: str = "shading.") -> Shading:
    """A `Shading` from a table of option values (missing ones take their defaults).

    key_prefix names the keys in messages: "shading." for the scene file, "option " for library/CLI options.
    """
    checks.check_keys(scene_name, key_prefix, table, (*SHADING_CHOICES, "renormalize"))
    values: dict[str, Any] = {field: checks.choice(scene_name, key_prefix + field, table[field], choices)
                              for field, choices in SHADING_CHOICES.items() if field in table}
    if "renormalize" in table:
        values["renormalize"] = checks.boolean(scene_name, key_prefix + "renormalize", table["renormalize"])
    return Shading(**values)
